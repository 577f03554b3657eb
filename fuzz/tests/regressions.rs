//! The fuzzing findings as regression tests: every reproducer kept in `fuzz/regressions/<target>/` replays
//! through its target (which asserts every invariant), and each finding also has a direct test of the property
//! on the public API. Runs on stable: `cargo test --manifest-path fuzz/Cargo.toml`.

use std::path::Path;

use nalgebra::{Const, Matrix2, Matrix3, U2, Vector2, Vector3};
use nfcore::{Counters, Error, Hold, Parameters, Reference, StepOptions, riccati};
use nfcore_fuzz::spec::{self, Sizes};
use nfcore_fuzz::targets;

/// Replays every file of `fuzz/regressions/<target>/`; returns how many there were.
fn replay(target: &str, run: fn(&[u8])) -> usize {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("regressions").join(target);
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return 0;
    };
    let mut count = 0;
    for entry in entries {
        let path = entry.expect("a directory entry").path();
        let data = std::fs::read(&path).expect("a readable reproducer");
        eprintln!("replaying {}", path.display());
        run(&data);
        count += 1;
    }
    count
}

#[test]
fn step_fixed_reproducers_replay_clean() {
    replay("step_fixed", targets::step_fixed);
}

#[test]
fn step_dynamic_reproducers_replay_clean() {
    replay("step_dynamic", targets::step_dynamic);
}

#[test]
fn design_reproducers_replay_clean() {
    replay("design", targets::design);
}

#[test]
fn riccati_reproducers_replay_clean() {
    assert!(replay("riccati", targets::riccati) >= 1);
}

#[test]
fn restore_reproducers_replay_clean() {
    replay("restore", targets::restore);
}

/// `s³ − 10²⁹ s² − 10²⁹ s − 10²⁹` has a root near +10²⁹: its companion matrix is not Hurwitz, and γ* must say
/// so rather than return a number (the Lyapunov iteration used to produce a positive definite X that does not
/// solve the equation).
#[test]
fn gamma_star_refuses_an_unstable_alpha_of_huge_coefficients() {
    let alpha = Vector3::repeat(-1.0006408691406249e29_f64);
    let a = riccati::companion(&alpha).unwrap();
    let b = riccati::input_vector(Const::<3>);
    let q = Matrix3::identity() * 1.75;
    assert_eq!(riccati::gamma_star(&a, &b, &q), Err(Error::NotHurwitz("a")));
    assert!(riccati::solve(&a, &b, &q, 1.0).is_err());
    // Large but stable, (s + 10⁶)(s + 2·10⁶)(s + 3·10⁶), is accepted.
    let stable = Vector3::new(6e18, 11e12, 6e6);
    assert!(riccati::gamma_star(&riccati::companion(&stable).unwrap(), &b, &q).is_ok());
}

/// The reference design of the step targets at n = 2, p = 2, 9 rules, as a controller.
fn controller() -> nfcore::Controller<f64, U2, U2, U2, Const<6>, Const<9>> {
    let sizes = Sizes {
        subsystems: 2,
        order: 2,
        labels: vec![3, 3],
    };
    let (design, parameters) = spec::build(&targets::reference_design(), &sizes).expect("the reference design");
    spec::controller(design, parameters)
}

fn reference(position: f64) -> Reference<f64, U2, U2> {
    Reference {
        trajectory: Matrix2::new(position, position, 0.0, 0.0),
        feedforward: Vector2::zeros(),
    }
}

/// Counters restored at `u64::MAX` (a checkpoint of a very long run, or a hostile one) saturate on the next
/// step; they used to overflow, a panic in debug builds.
#[test]
fn counters_restored_at_the_maximum_saturate() {
    let mut c = controller();
    let full = Counters {
        steps: u64::MAX,
        adaptations: u64::MAX,
        deadzone: u64::MAX,
        supervisor_interventions: u64::MAX,
        projections: u64::MAX,
        saturated: u64::MAX,
        missing: u64::MAX,
    };
    c.set_counters(full);
    c.step(&Matrix2::zeros(), &reference(0.3), 1e-3).expect("a step");
    c.missing_step(Hold::Last);
    assert_eq!(c.counters(), full);
}

/// A missing measurement held by `Hold::Last` returns the last control limited to this step's input limits:
/// the control of an unlimited step used to come back above them.
#[test]
fn a_held_control_obeys_the_input_limits() {
    let mut c = controller();
    let u = *c.step(&Matrix2::zeros(), &reference(3.0), 1e-3).expect("a step").u;
    assert!(u.amax() > 1.0, "the unlimited control {u}");
    let limits = Vector2::new(1.0, 0.5);
    let options = StepOptions {
        input_limits: Some(&limits),
        on_missing: Some(Hold::Last),
        ..StepOptions::default()
    };
    let x = Matrix2::new(f64::NAN, 0.0, 0.0, 0.0);
    let report = c.step_with(&x, &reference(3.0), 1e-3, &options).expect("a held step");
    assert!(!report.measured);
    for (u, l) in report.u.iter().zip(limits.iter()) {
        assert!(u.abs() <= *l, "held |u| = {u} above the limit {l}");
    }
}

/// An implication location (23) divides by the credit ω_ii: with a subnormal credit in f32 it overflows, and the
/// call now says so instead of returning infinity.
#[test]
fn an_implication_location_beyond_the_range_is_an_error() {
    let sizes = Sizes {
        subsystems: 2,
        order: 2,
        labels: vec![3, 3],
    };
    let (design, _) = spec::build::<f32, U2, U2, U2, Const<6>, Const<9>>(&targets::reference_design(), &sizes)
        .expect("the reference design");
    let parameters = Parameters::from_slices(2, 9, &[1.0; 18], &[0.0; 18], &[1e-40; 36]).expect("parameters");
    let mut c = nfcore::Controller::new(design, parameters).expect("a controller");
    c.freeze(true);
    let reference = Reference {
        trajectory: nalgebra::Matrix2::<f32>::zeros(),
        feedforward: nalgebra::Vector2::zeros(),
    };
    c.step(&nalgebra::Matrix2::zeros(), &reference, 1e-3).expect("a step");
    let mut out = [0.0_f32; 9];
    assert!(matches!(c.implication_locations(0, &mut out), Err(Error::Overflow(_))));
    // A credit of ordinary size has finite locations.
    let ordinary = Parameters::from_slices(2, 9, &[1.0; 18], &[0.0; 18], &[0.5; 36]).expect("parameters");
    c.set_parameters(ordinary).expect("in the box");
    c.step(&nalgebra::Matrix2::zeros(), &reference, 1e-3).expect("a step");
    c.implication_locations(0, &mut out).expect("finite locations");
    assert!(out.iter().all(|v| v.is_finite()));
}
