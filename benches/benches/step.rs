//! The controller step (inference, supervisor, adaptation) and `Controller::evaluate` (inference and supervisor
//! only) of both experiments, in f64 and f32, fixed (`Const`) and runtime (`Dyn`) sizes, at states taken along
//! the reference trajectories of §7, split into steps that adapt and steps inside the deadzone.
//!
//! `cargo bench -p nfbench --bench step`

use std::hint::black_box;
use std::time::{Duration, Instant as Clock};

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DefaultAllocator, Dim, DimMul, Dyn};
use nfbench::{Instant, pendulum_instants, robot_instants, split, to_dyn};
use nfcore::dims::ControllerAllocator;
use nfcore::{Controller, Real};
use nfpaper::{pendulum, robot};

/// Every 20th instant of the 20 s runs: 1000 states per experiment.
const STRIDE: usize = 20;

type Points<T, P, N> = Vec<nfbench::Point<T, P, N>>;

/// Steps `controller` through `points` in turn, one step per iteration.
fn bench_steps<T, N, P, K, L, M>(
    c: &mut Criterion,
    name: &str,
    controller: &Controller<T, N, P, K, L, M>,
    points: &Points<T, P, N>,
) where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    if points.is_empty() {
        eprintln!("{name}: no such state on the trajectory, skipped");
        return;
    }
    let dt = T::lit(1e-3);
    let mut ctrl = controller.clone();
    let mut k = 0;
    c.bench_function(&format!("{name}/step"), |b| {
        b.iter(|| {
            let (x, r) = &points[k];
            k = (k + 1) % points.len();
            black_box(ctrl.step(black_box(x), black_box(r), dt).map(|report| report.u[0]).ok())
        })
    });
    let mut ctrl = controller.clone();
    let mut k = 0;
    c.bench_function(&format!("{name}/evaluate"), |b| {
        b.iter(|| {
            let (x, r) = &points[k];
            k = (k + 1) % points.len();
            black_box(ctrl.evaluate(black_box(x), black_box(r)).map(|u| u[0]).ok())
        })
    });
}

/// The adapting step with the experiment's parameters: each pass through `points` steps a fresh copy of
/// `controller` (copied outside the timed region), as the 20 s run's parameters are. Stepped through the same
/// states for long, as `…/step` does, the parameters drift to the edge of the box M and the projection acts on
/// every step (BENCHMARKS.md, "What bounds the robot's adapting step").
fn bench_fresh_steps<T, N, P, K, L, M>(
    c: &mut Criterion,
    name: &str,
    controller: &Controller<T, N, P, K, L, M>,
    points: &Points<T, P, N>,
) where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    let dt = T::lit(1e-3);
    c.bench_function(&format!("{name}/step-fresh"), |b| {
        b.iter_custom(|iterations| {
            let (mut total, mut left) = (Duration::ZERO, iterations);
            while left > 0 && !points.is_empty() {
                let mut ctrl = controller.clone();
                let pass = points.len().min(usize::try_from(left).unwrap_or(usize::MAX));
                let start = Clock::now();
                for (x, r) in &points[..pass] {
                    black_box(ctrl.step(black_box(x), black_box(r), dt).map(|report| report.u[0]).ok());
                }
                total += start.elapsed();
                left -= pass as u64;
            }
            total
        })
    });
}

/// Both kinds of step of one controller and of its runtime-size copy.
fn bench_both<T, N, P, K, L, M>(
    c: &mut Criterion,
    name: &str,
    controller: Controller<T, N, P, K, L, M>,
    instants: &[Instant],
) where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    let (adapting, deadzone) = split(&controller, instants).expect("the trajectory is feasible");
    eprintln!(
        "{name}: {} states outside the deadzone, {} inside",
        adapting.len(),
        deadzone.len()
    );
    let runtime = to_dyn(&controller).expect("the same design with runtime sizes");
    let (adapting_dyn, deadzone_dyn) =
        split::<T, Dyn, Dyn, Dyn, Dyn, Dyn>(&runtime, instants).expect("the trajectory is feasible");
    bench_steps(c, &format!("{name}/const/adapting"), &controller, &adapting);
    bench_fresh_steps(c, &format!("{name}/const/adapting"), &controller, &adapting);
    bench_steps(c, &format!("{name}/const/deadzone"), &controller, &deadzone);
    bench_steps::<T, Dyn, Dyn, Dyn, Dyn, Dyn>(c, &format!("{name}/dyn/adapting"), &runtime, &adapting_dyn);
    bench_fresh_steps::<T, Dyn, Dyn, Dyn, Dyn, Dyn>(c, &format!("{name}/dyn/adapting"), &runtime, &adapting_dyn);
    bench_steps::<T, Dyn, Dyn, Dyn, Dyn, Dyn>(c, &format!("{name}/dyn/deadzone"), &runtime, &deadzone_dyn);
}

fn steps(c: &mut Criterion) {
    let pendulum = pendulum_instants(0, STRIDE).expect("the pendulum run of section 7");
    let robot = robot_instants(robot::DEADZONES[0], 0, STRIDE).expect("the robot run of section 7");
    bench_both(
        c,
        "pendulum/f64",
        pendulum::controller::<f64>(0).expect("design"),
        &pendulum,
    );
    bench_both(
        c,
        "pendulum/f32",
        pendulum::controller::<f32>(0).expect("design"),
        &pendulum,
    );
    let d0 = robot::DEADZONES[0];
    bench_both(c, "robot/f64", robot::controller::<f64>(d0, 0).expect("design"), &robot);
    bench_both(
        c,
        "robot/f32",
        robot::controller::<f32>(d0 as f32, 0).expect("design"),
        &robot,
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    targets = steps
}
criterion_main!(benches);
