//! A fixed number of controller steps at states along the trajectories of §7, for instruction counts under
//! callgrind (which repeat exactly, unlike wall-clock times):
//!
//! `valgrind --tool=callgrind --toggle-collect='*drive*' target/release/examples/profile robot 1000`
//!
//! Arguments: `pendulum` or `robot`, the number of steps, then `deadzone` to take the states inside the deadzone,
//! `dyn` for the runtime-size (`Dyn`) copy of the controller and `after=STEPS` to take that many steps first,
//! uncounted (parameters driven to the edge of the box M, as in the criterion bench), in any order.

use std::hint::black_box;

use nalgebra::Dyn;

use nfbench::{DynController, pendulum_instants, robot_instants, split, to_dyn};
use nfpaper::{pendulum, robot};

fn main() -> Result<(), nfcore::Error> {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map_or("robot", String::as_str);
    let steps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1000);
    let inside = args.iter().skip(3).any(|s| s == "deadzone");
    let runtime = args.iter().skip(3).any(|s| s == "dyn");
    let after = args
        .iter()
        .skip(3)
        .find_map(|s| s.strip_prefix("after=")?.parse().ok())
        .unwrap_or(0);
    let sum = if which == "pendulum" {
        measure(
            pendulum::controller::<f64>(0)?,
            &pendulum_instants(0, 20)?,
            (after, steps),
            inside,
            runtime,
        )?
    } else {
        let d0 = robot::DEADZONES[0];
        measure(
            robot::controller::<f64>(d0, 0)?,
            &robot_instants(d0, 0, 20)?,
            (after, steps),
            inside,
            runtime,
        )?
    };
    println!("{which}: {steps} steps, sum of u {sum}");
    Ok(())
}

/// Steps `ctrl` (or its runtime-size copy) through the adapting or the deadzone states of `instants`.
fn measure<N, P, K, L, M>(
    ctrl: nfcore::Controller<f64, N, P, K, L, M>,
    instants: &[nfbench::Instant],
    (after, steps): (usize, usize),
    inside: bool,
    runtime: bool,
) -> Result<f64, nfcore::Error>
where
    N: nalgebra::DimMul<N>,
    P: nalgebra::Dim,
    K: nalgebra::Dim,
    L: nalgebra::Dim,
    M: nalgebra::Dim,
    nalgebra::DefaultAllocator: nfcore::dims::ControllerAllocator<N, P, K, L, M>,
{
    if runtime {
        let mut ctrl: DynController<f64> = to_dyn(&ctrl)?;
        let (adapting, deadzone) = split::<f64, Dyn, Dyn, Dyn, Dyn, Dyn>(&ctrl, instants)?;
        let points = if inside { &deadzone } else { &adapting };
        warm::<f64, Dyn, Dyn, Dyn, Dyn, Dyn>(&mut ctrl, points, after)?;
        drive::<f64, Dyn, Dyn, Dyn, Dyn, Dyn>(&mut ctrl, points, steps)
    } else {
        let mut ctrl = ctrl;
        let (adapting, deadzone) = split(&ctrl, instants)?;
        let points = if inside { &deadzone } else { &adapting };
        warm(&mut ctrl, points, after)?;
        drive(&mut ctrl, points, steps)
    }
}

/// The steps before the measured loop, out of line and apart from it.
#[inline(never)]
fn warm<T, N, P, K, L, M>(
    ctrl: &mut nfcore::Controller<T, N, P, K, L, M>,
    points: &[nfbench::Point<T, P, N>],
    steps: usize,
) -> Result<(), nfcore::Error>
where
    T: nfcore::Real,
    N: nalgebra::DimMul<N>,
    P: nalgebra::Dim,
    K: nalgebra::Dim,
    L: nalgebra::Dim,
    M: nalgebra::Dim,
    nalgebra::DefaultAllocator: nfcore::dims::ControllerAllocator<N, P, K, L, M>,
{
    for k in 0..steps {
        let (x, r) = &points[k % points.len()];
        black_box(ctrl.step(black_box(x), r, T::lit(1e-3))?);
    }
    Ok(())
}

/// The measured loop, kept out of line so that callgrind can count it alone.
#[inline(never)]
fn drive<T, N, P, K, L, M>(
    ctrl: &mut nfcore::Controller<T, N, P, K, L, M>,
    points: &[nfbench::Point<T, P, N>],
    steps: usize,
) -> Result<T, nfcore::Error>
where
    T: nfcore::Real,
    N: nalgebra::DimMul<N>,
    P: nalgebra::Dim,
    K: nalgebra::Dim,
    L: nalgebra::Dim,
    M: nalgebra::Dim,
    nalgebra::DefaultAllocator: nfcore::dims::ControllerAllocator<N, P, K, L, M>,
{
    let mut sum = T::zero();
    for k in 0..steps {
        let (x, r) = &points[k % points.len()];
        sum += ctrl.step(black_box(x), r, T::lit(1e-3))?.u[0];
    }
    Ok(sum)
}
