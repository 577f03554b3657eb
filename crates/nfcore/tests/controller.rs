//! The controller's cross-module properties: (31) = (32), the symmetric invariant of (39), parameter bounds,
//! error handling that leaves the state unchanged.

mod common;

use common::{Rng, dyn_design, settings, uniform_parameters};
use nalgebra::{DMatrix, DVector, Dyn};
use nfcore::{Controller, Error, Projection, Reference};

type DynController = Controller<f64, Dyn, Dyn, Dyn, Dyn, Dyn>;
type Case<'a> = (&'a DMatrix<f64>, &'a Reference<f64, Dyn, Dyn>, f64, Error);

fn reference(n: usize, rng: &mut Rng, scale: f64) -> Reference<f64, Dyn, Dyn> {
    Reference {
        trajectory: DMatrix::from_fn(2, n, |_, _| rng.uniform(-scale, scale)),
        feedforward: DVector::from_fn(n, |_, _| rng.uniform(-scale, scale)),
    }
}

fn random_controller(n: usize, symmetric: bool, projection: Projection, rng: &mut Rng) -> DynController {
    let inputs: Vec<usize> = (0..n).map(|i| 2 * i).collect();
    let design = dyn_design(n, &inputs, [10.0, 7.0], settings(0.0, projection, symmetric, 0.1));
    let m = design.rules();
    let centres: Vec<f64> = (0..n * m).map(|_| rng.uniform(-10.0, 10.0)).collect();
    let params = uniform_parameters(n, m, |i, j| centres[i * m + j], 0.3, 1.0, 0.2);
    Controller::new(design, params).unwrap()
}

#[test]
fn cascade_31_equals_decoupling_law_32() {
    let mut rng = Rng(7);
    for n in [2, 3] {
        let mut ctrl = random_controller(n, false, Projection::Componentwise, &mut rng);
        // Random credits so that Ĉ is generically invertible.
        let mut params = ctrl.parameters().clone();
        for w in params.omega.iter_mut() {
            *w = rng.uniform(-1.5, 1.5);
        }
        ctrl.set_parameters(params).unwrap();
        for _ in 0..50 {
            let x = DMatrix::from_fn(2, n, |_, _| rng.uniform(-1.0, 1.0));
            let r = reference(n, &mut rng, 1.0);
            let view = ctrl.cascade(&x, &r).unwrap();
            let cascade = view.cascade_u.expect("C invertible for random credits");
            let scale = view.u.norm().max(1.0);
            assert!((cascade - &view.u).norm() <= 1e-9 * scale, "n = {n}");
            // (26): u0 = D⁻¹(f̂ + r) and Ĝ u = f̂ + r share the right-hand side.
            let g = &view.d + &view.c;
            assert!((&view.d * &view.u0 - &g * &view.u).norm() <= 1e-9 * scale);
        }
    }
}

#[test]
fn single_subsystem_has_no_cascade() {
    let mut rng = Rng(3);
    let mut ctrl = random_controller(1, false, Projection::Componentwise, &mut rng);
    let x = DMatrix::from_element(2, 1, 0.1);
    let view = ctrl.cascade(&x, &reference(1, &mut rng, 0.5)).unwrap();
    assert!(view.w.is_none() && view.cascade_u.is_none());
    assert_eq!(view.c, DMatrix::zeros(1, 1));
    assert!((view.u0[0] - view.u[0]).abs() < 1e-12);
}

#[test]
fn symmetric_variant_keeps_credits_equal_bit_for_bit() {
    for projection in [Projection::Componentwise, Projection::Radial] {
        let mut rng = Rng(11);
        let mut ctrl = random_controller(3, true, projection, &mut rng);
        let mut adapted = 0;
        for _ in 0..10_000 {
            let x = DMatrix::from_fn(2, 3, |_, _| rng.uniform(-1.5, 1.5));
            let report = ctrl.step(&x, &reference(3, &mut rng, 1.0), 1e-3).unwrap();
            adapted += usize::from(report.adapted);
            assert!(ctrl.parameters().credits_symmetric());
        }
        assert!(adapted > 9_000, "the test must exercise adaptation ({adapted})");
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]

    /// Whatever the inputs, every parameter stays in M widened by ε*, for both projections' box-keeping form.
    #[test]
    fn parameters_stay_in_the_widened_box_under_adversarial_inputs(
        seed in 1u64..u64::MAX,
        scale in 1.0f64..100.0,
        symmetric in proptest::bool::ANY,
    ) {
        let mut rng = Rng(seed);
        let mut ctrl = random_controller(2, symmetric, Projection::Componentwise, &mut rng);
        let b = ctrl.design().settings().bounds;
        for _ in 0..2_000 {
            // Large errors and references drive every parameter outward as fast as the gains allow.
            let x = DMatrix::from_fn(2, 2, |_, _| rng.uniform(-3.0, 3.0));
            let dt = rng.uniform(1e-4, 5e-2);
            let _ = ctrl.step(&x, &reference(2, &mut rng, scale), dt);
            let p = ctrl.parameters();
            proptest::prop_assert!(p.theta_c.iter().all(|v| v.abs() <= b.centres + b.boundary_layer));
            proptest::prop_assert!(p.theta_a.iter().all(|v| v.abs() <= b.spreads + b.boundary_layer));
            proptest::prop_assert!(p.omega.iter().all(|v| v.abs() <= b.credits + b.boundary_layer));
        }
        proptest::prop_assert!(ctrl.counters().projections > 0, "the inputs must reach the bounds");
    }
}

#[test]
fn bad_input_is_rejected_and_changes_nothing() {
    let mut rng = Rng(9);
    let mut ctrl = random_controller(2, false, Projection::Componentwise, &mut rng);
    let good_x = DMatrix::from_element(2, 2, 0.2);
    let good_r = reference(2, &mut rng, 0.5);
    ctrl.step(&good_x, &good_r, 1e-3).unwrap();
    let before = (ctrl.parameters().clone(), ctrl.counters(), ctrl.control().clone());

    let mut nan_x = good_x.clone();
    nan_x[(1, 0)] = f64::NAN;
    let mut inf_r = good_r.clone();
    inf_r.feedforward[1] = f64::INFINITY;
    let short_x = DMatrix::from_element(2, 1, 0.2);
    let short_r = Reference {
        trajectory: DMatrix::zeros(1, 2),
        feedforward: DVector::zeros(2),
    };
    let cases: [Case<'_>; 6] = [
        (&nan_x, &good_r, 1e-3, Error::NonFinite("x")),
        (&good_x, &inf_r, 1e-3, Error::NonFinite("reference feedforward")),
        (&good_x, &good_r, 0.0, Error::NonPositive("dt")),
        (&good_x, &good_r, f64::NAN, Error::NonFinite("dt")),
        (
            &short_x,
            &good_r,
            1e-3,
            Error::Dimension {
                name: "x (columns: subsystems n)",
                expected: 2,
                found: 1,
            },
        ),
        (
            &good_x,
            &short_r,
            1e-3,
            Error::Dimension {
                name: "reference trajectory (rows: order p)",
                expected: 2,
                found: 1,
            },
        ),
    ];
    for (x, r, dt, expected) in cases {
        assert_eq!(ctrl.step(x, r, dt).err(), Some(expected));
        assert_eq!(
            (ctrl.parameters().clone(), ctrl.counters(), ctrl.control().clone()),
            before
        );
    }
}

#[test]
fn set_parameters_validates_and_keeps_the_old_ones_on_error() {
    let mut rng = Rng(2);
    let mut ctrl = random_controller(2, true, Projection::Componentwise, &mut rng);
    let before = ctrl.parameters().clone();
    let mut outside = before.clone();
    outside.theta_c[0] = 15.2;
    assert!(matches!(
        ctrl.set_parameters(outside),
        Err(Error::OutOfRange { name: "theta_c", .. })
    ));
    let mut asymmetric = before.clone();
    asymmetric.credits_mut(0, 1).unwrap()[3] = 0.25;
    assert!(matches!(ctrl.set_parameters(asymmetric), Err(Error::Inconsistent(_))));
    let mut nan = before.clone();
    nan.omega[5] = f64::NAN;
    assert_eq!(ctrl.set_parameters(nan), Err(Error::NonFinite("omega")));
    assert_eq!(ctrl.parameters(), &before);
}

#[test]
fn frozen_controller_does_not_learn() {
    let mut rng = Rng(4);
    let mut ctrl = random_controller(2, false, Projection::Componentwise, &mut rng);
    ctrl.freeze(true);
    let before = ctrl.parameters().clone();
    for _ in 0..100 {
        let x = DMatrix::from_fn(2, 2, |_, _| rng.uniform(-1.0, 1.0));
        let report = ctrl.step(&x, &reference(2, &mut rng, 1.0), 1e-3).unwrap();
        assert!(!report.adapted);
    }
    assert_eq!(ctrl.parameters(), &before);
    assert_eq!(ctrl.counters().steps, 100);
}
