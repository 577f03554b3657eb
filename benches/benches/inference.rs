//! Inference alone: the firing strengths of the grid rule bases (`GridRuleBase::firing_strengths`) and the
//! centre-average FS-RCA output (`FuzzySystem::centre_average`) of both experiments' rule bases, in f64 and f32,
//! at states taken along the reference trajectories of §7.
//!
//! `cargo bench -p nfbench --bench inference`

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DefaultAllocator, Dim, OVector, allocator::Allocator};
use nfbench::{Instant, pendulum_instants, robot_instants};
use nfcore::{FuzzySystem, GridRuleBase, Real, Shape};
use nfpaper::{pendulum, robot};

const STRIDE: usize = 20;

fn states<T: Real>(instants: &[Instant]) -> Vec<Vec<T>> {
    instants
        .iter()
        .map(|i| i.state.iter().map(|&v| T::lit(v)).collect())
        .collect()
}

fn bench_rule_base<T, K, L, M>(c: &mut Criterion, name: &str, rb: GridRuleBase<T, K, L, M>, states: &[Vec<T>])
where
    T: Real,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: Allocator<K> + Allocator<L> + Allocator<M>,
{
    let m = rb.rules();
    let mut strengths = vec![T::zero(); m];
    let mut k = 0;
    c.bench_function(&format!("{name}/firing_strengths"), |b| {
        b.iter(|| {
            let s = &states[k];
            k = (k + 1) % states.len();
            black_box(rb.firing_strengths(black_box(s), &mut strengths).ok());
            black_box(strengths[0])
        })
    });
    // Consequents as the controller's first step sees them: centres spread over ±12, skewed spreads (so the
    // spread regressor is needed), unit credits.
    let dm = rb.rules_dim();
    let centres = OVector::<T, M>::from_fn_generic(dm, nalgebra::U1, |j, _| T::lit(24.0 * j as f64 / m as f64 - 12.0));
    let left = OVector::<T, M>::from_element_generic(dm, nalgebra::U1, T::lit(2.0));
    let right = OVector::<T, M>::from_element_generic(dm, nalgebra::U1, T::lit(1.5));
    let fs = FuzzySystem::with_unit_credits(rb, centres, left, right, Shape::TypeIII { b: T::lit(2.0) })
        .expect("valid consequents");
    let mut k = 0;
    c.bench_function(&format!("{name}/centre_average"), |b| {
        b.iter(|| {
            let s = &states[k];
            k = (k + 1) % states.len();
            black_box(fs.centre_average(black_box(s), &mut strengths).ok())
        })
    });
}

fn inference(c: &mut Criterion) {
    let pendulum = pendulum_instants(0, STRIDE).expect("the pendulum run of section 7");
    let robot = robot_instants(robot::DEADZONES[0], 0, STRIDE).expect("the robot run of section 7");
    bench_rule_base(
        c,
        "pendulum/f64",
        pendulum::rule_base::<f64>().expect("rule base"),
        &states(&pendulum),
    );
    bench_rule_base(
        c,
        "pendulum/f32",
        pendulum::rule_base::<f32>().expect("rule base"),
        &states(&pendulum),
    );
    bench_rule_base(
        c,
        "robot/f64",
        robot::rule_base::<f64>().expect("rule base"),
        &states(&robot),
    );
    bench_rule_base(
        c,
        "robot/f32",
        robot::rule_base::<f32>().expect("rule base"),
        &states(&robot),
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    targets = inference
}
criterion_main!(benches);
