//! The Riccati design (35) of both experiments: `nfcore::riccati::solve` for the pendulum's α = (10, 100) and
//! the robot's α = (100, 65), Q = 10 I, ρ = 0.5, in f64 and f32.
//!
//! `cargo bench -p nfbench --bench design`

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Matrix2, U2, Vector2};
use nfcore::Real;
use nfcore::riccati::{companion, input_vector, solve};
use nfpaper::{pendulum, robot};

fn bench_solve<T: Real>(c: &mut Criterion, name: &str, alpha: [f64; 2], q: f64, rho: f64) {
    let a = companion(&Vector2::new(T::lit(alpha[0]), T::lit(alpha[1]))).expect("positive alpha");
    let b = input_vector::<T, U2>(U2);
    let q = Matrix2::identity() * T::lit(q);
    let rho = T::lit(rho);
    c.bench_function(&format!("{name}/riccati_solve"), |bench| {
        bench.iter(|| black_box(solve(black_box(&a), &b, &q, rho).map(|s| s.p[(0, 0)]).ok()))
    });
}

fn design(c: &mut Criterion) {
    bench_solve::<f64>(c, "pendulum/f64", pendulum::ALPHA, pendulum::Q, pendulum::RHO);
    bench_solve::<f32>(c, "pendulum/f32", pendulum::ALPHA, pendulum::Q, pendulum::RHO);
    bench_solve::<f64>(c, "robot/f64", robot::ALPHA, robot::Q, robot::RHO);
    bench_solve::<f32>(c, "robot/f32", robot::ALPHA, robot::Q, robot::RHO);
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    targets = design
}
criterion_main!(benches);
