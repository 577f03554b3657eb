//! A fixed number of controller steps at states along the trajectories of §7, for instruction counts under
//! callgrind (which repeat exactly, unlike wall-clock times):
//!
//! `valgrind --tool=callgrind --toggle-collect='*drive*' target/release/examples/profile robot 1000`
//!
//! Arguments: `pendulum` or `robot`, the number of steps, and `deadzone` to take the states inside the deadzone.

use std::hint::black_box;

use nfbench::{pendulum_instants, robot_instants, split};
use nfpaper::{pendulum, robot};

fn main() -> Result<(), nfcore::Error> {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map_or("robot", String::as_str);
    let steps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1000);
    let inside = args.get(3).is_some_and(|s| s == "deadzone");
    let sum = if which == "pendulum" {
        let mut ctrl = pendulum::controller::<f64>(0)?;
        let (adapting, deadzone) = split(&ctrl, &pendulum_instants(0, 20)?)?;
        let points = if inside { deadzone } else { adapting };
        drive(&mut ctrl, &points, steps)?
    } else {
        let mut ctrl = robot::controller::<f64>(robot::DEADZONES[0], 0)?;
        let (adapting, deadzone) = split(&ctrl, &robot_instants(robot::DEADZONES[0], 0, 20)?)?;
        let points = if inside { deadzone } else { adapting };
        drive(&mut ctrl, &points, steps)?
    };
    println!("{which}: {steps} steps, sum of u {sum}");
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
