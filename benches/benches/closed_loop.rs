//! A 20 s closed loop of each experiment of §7 in Rust (`nfpaper::closed_loop::run`): the controller at 1 kHz and
//! the plant by RK4, 20 000 steps, from a fresh controller each time (seed 0, f64).
//!
//! `cargo bench -p nfbench --bench closed_loop`

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use nfpaper::{pendulum, robot, run};
use nfplants::{InvertedPendulum, TwoLinkRobot};

fn closed_loop(c: &mut Criterion) {
    let mut group = c.benchmark_group("closed_loop_20s");
    group.sample_size(10).measurement_time(Duration::from_secs(5));
    let plant = InvertedPendulum::default();
    let fresh = pendulum::controller::<f64>(0).expect("design");
    group.bench_function("pendulum/f64", |b| {
        b.iter(|| {
            let mut ctrl = fresh.clone();
            let steps = (pendulum::DURATION / pendulum::DT).round() as u64;
            let x0 = InvertedPendulum::initial_state();
            black_box(
                run(
                    &mut ctrl,
                    &plant,
                    &InvertedPendulum::reference(),
                    x0,
                    pendulum::DT,
                    steps,
                    5.0,
                    |_| {},
                )
                .ok(),
            )
        })
    });
    let plant = TwoLinkRobot::default();
    let fresh = robot::controller::<f64>(robot::DEADZONES[0], 0).expect("design");
    group.bench_function("robot/f64", |b| {
        b.iter(|| {
            let mut ctrl = fresh.clone();
            let steps = (robot::DURATION / robot::DT).round() as u64;
            let x0 = TwoLinkRobot::initial_state();
            black_box(
                run(
                    &mut ctrl,
                    &plant,
                    &TwoLinkRobot::reference(),
                    x0,
                    robot::DT,
                    steps,
                    5.0,
                    |_| {},
                )
                .ok(),
            )
        })
    });
    group.finish();
}

criterion_group!(benches, closed_loop);
criterion_main!(benches);
