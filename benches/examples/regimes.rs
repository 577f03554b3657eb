//! The control step in its two regimes, timed as the minimum (and median) over batches, which a loaded machine
//! disturbs less than a mean:
//!
//! - fresh: every batch steps a copy of the experiment's controller once through the recorded states, as the
//!   20 s run's parameters are;
//! - after many steps: one controller stepped through the same states again and again (as the criterion bench
//!   does), so that its parameters drift to the edge of the box M and the projection acts.
//!
//! `cargo run --release -p nfbench --example regimes -- robot [steps before the second regime]`

use std::hint::black_box;
use std::time::Instant as Clock;

use nalgebra::{DefaultAllocator, Dim, DimMul};
use nfbench::{Instant, Point, pendulum_instants, robot_instants, split};
use nfcore::Controller;
use nfcore::dims::ControllerAllocator;
use nfpaper::{pendulum, robot};

/// Batches timed in each regime.
const BATCHES: usize = 300;

/// The smallest and the median of `times`.
fn min_median(mut times: Vec<f64>) -> (f64, f64) {
    times.sort_by(f64::total_cmp);
    (
        times.first().copied().unwrap_or(0.0),
        times.get(times.len() / 2).copied().unwrap_or(0.0),
    )
}

/// Nanoseconds per step (or evaluation) of one pass of `ctrl` through `points`.
fn batch<N, P, K, L, M>(ctrl: &mut Controller<f64, N, P, K, L, M>, points: &[Point<f64, P, N>], evaluate: bool) -> f64
where
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    let start = Clock::now();
    for (x, r) in points {
        if evaluate {
            black_box(ctrl.evaluate(black_box(x), black_box(r)).map(|u| u[0]).ok());
        } else {
            black_box(
                ctrl.step(black_box(x), black_box(r), 1e-3)
                    .map(|report| report.u[0])
                    .ok(),
            );
        }
    }
    start.elapsed().as_nanos() as f64 / points.len().max(1) as f64
}

fn measure<N, P, K, L, M>(name: &str, initial: &Controller<f64, N, P, K, L, M>, instants: &[Instant], warm: usize)
where
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    let (adapting, deadzone) = split(initial, instants).expect("the trajectory is feasible");
    for (kind, points, evaluations) in [
        ("adapting", &adapting, [false, true].as_slice()),
        ("deadzone", &deadzone, &[false]),
    ] {
        for &evaluate in evaluations {
            let fresh = (0..BATCHES)
                .map(|_| batch(&mut initial.clone(), points, evaluate))
                .collect();
            let mut ctrl = initial.clone();
            for _ in 0..warm / points.len().max(1) {
                batch(&mut ctrl, points, evaluate);
            }
            let after = (0..BATCHES).map(|_| batch(&mut ctrl, points, evaluate)).collect();
            let ((fresh_min, fresh_median), (after_min, after_median)) = (min_median(fresh), min_median(after));
            let projections = ctrl.counters().projections;
            let what = if evaluate { "evaluate" } else { "step" };
            println!(
                "{name} {kind} {what}: fresh {fresh_min:.0} ns (median {fresh_median:.0}); after {warm} steps \
                 {after_min:.0} ns (median {after_median:.0}), {projections} projections in all"
            );
        }
    }
}

fn main() -> Result<(), nfcore::Error> {
    let which = std::env::args().nth(1).unwrap_or_else(|| "robot".into());
    let warm = std::env::args().nth(2).and_then(|s| s.parse().ok()).unwrap_or(400_000);
    if which == "pendulum" {
        measure(
            "pendulum",
            &pendulum::controller::<f64>(0)?,
            &pendulum_instants(0, 20)?,
            warm,
        );
    } else {
        let d0 = robot::DEADZONES[0];
        measure(
            "robot",
            &robot::controller::<f64>(d0, 0)?,
            &robot_instants(d0, 0, 20)?,
            warm,
        );
    }
    Ok(())
}
