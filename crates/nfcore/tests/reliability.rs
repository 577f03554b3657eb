//! A total, atomic step over the whole range of the scalar type: every `Ok` is finite and leaves the parameters in
//! M widened by ε*; every error leaves everything a caller can read exactly as it was. Then the extensions of the
//! step: input limits and missing measurements.

mod common;

use common::{Rng, dyn_design, settings, uniform_parameters};
use nalgebra::{DMatrix, DVector, Dyn};
use nfcore::{
    Controller, Design, Error, GridRuleBase, Hold, Membership, Projection, Reference, Saturation, Shape, StepOptions,
};
use proptest::prelude::*;

type DynController = Controller<f64, Dyn, Dyn, Dyn, Dyn, Dyn>;

/// Everything a caller can read between steps.
#[derive(Debug, PartialEq)]
struct Snapshot {
    parameters: nfcore::Parameters<f64, Dyn, Dyn>,
    counters: nfcore::Counters,
    control: Vec<f64>,
    strengths: Vec<Vec<f64>>,
    locations: Vec<Vec<f64>>,
}

fn snapshot(ctrl: &DynController) -> Snapshot {
    let (n, m) = (ctrl.design().subsystems(), ctrl.design().rules());
    let locations = (0..n)
        .map(|i| {
            let mut out = vec![0.0; m];
            ctrl.implication_locations(i, &mut out).unwrap();
            out
        })
        .collect();
    Snapshot {
        parameters: ctrl.parameters().clone(),
        counters: ctrl.counters(),
        control: ctrl.control().iter().copied().collect(),
        strengths: (0..n).map(|i| ctrl.strengths(i).unwrap().to_vec()).collect(),
        locations,
    }
}

/// Bits of every value, so that a NaN compares equal to itself and −0 differs from +0.
fn bits(s: &Snapshot) -> Vec<u64> {
    let p = &s.parameters;
    p.theta_c
        .iter()
        .chain(p.theta_a.iter())
        .chain(p.omega.iter())
        .chain(s.control.iter())
        .chain(s.strengths.iter().flatten())
        .chain(s.locations.iter().flatten())
        .map(|v| v.to_bits())
        .collect()
}

fn controller(n: usize, symmetric: bool, projection: Projection, gain: f64) -> DynController {
    let inputs: Vec<usize> = (0..n).map(|i| 2 * i).collect();
    let mut design_settings = settings(0.0, projection, symmetric, 0.1);
    design_settings.bounds.centres = 15.0;
    let design = dyn_design(n, &inputs, [10.0, 7.0], design_settings);
    let m = design.rules();
    let params = uniform_parameters(n, m, |i, j| ((i * m + j) % 7) as f64 - 3.0, 0.3, 1.0, 0.2);
    let mut ctrl = Controller::new(design, params).unwrap();
    // Scale the rates by re-building with larger gains when asked: the paths where u·σ overflows first.
    if gain != 1.0 {
        let d = ctrl.design().clone();
        let mut gains = d.gains().clone();
        gains.centres *= gain;
        gains.spreads *= gain;
        gains.credits *= gain;
        let rebuilt = nfcore::Design::new(
            DVector::from_vec((0..n).map(|i| d.rule_base(i).unwrap().clone()).collect()),
            d.shape(),
            d.alpha().clone(),
            DVector::from_vec((0..n).map(|i| d.riccati(i).unwrap().clone()).collect()),
            gains,
            d.settings(),
        )
        .unwrap();
        ctrl = Controller::new(rebuilt, ctrl.parameters().clone()).unwrap();
    }
    ctrl
}

fn reference(n: usize, value: f64) -> Reference<f64, Dyn, Dyn> {
    Reference {
        trajectory: DMatrix::from_element(2, n, value),
        feedforward: DVector::from_element(n, value),
    }
}

fn in_box(ctrl: &DynController) -> bool {
    let b = ctrl.design().settings().bounds;
    let p = ctrl.parameters();
    let inside = |values: &[f64], bound: f64| {
        values
            .iter()
            .all(|v| v.is_finite() && v.abs() <= bound + b.boundary_layer)
    };
    inside(p.theta_c.as_slice(), b.centres)
        && inside(p.theta_a.as_slice(), b.spreads)
        && inside(p.omega.as_slice(), b.credits)
}

/// One step, checking the contract: an `Ok` is finite and in the box, an error changes nothing.
fn checked_step(ctrl: &mut DynController, x: &DMatrix<f64>, r: &Reference<f64, Dyn, Dyn>, dt: f64) -> bool {
    let before = snapshot(ctrl);
    match ctrl.step(x, r, dt) {
        Ok(report) => {
            assert!(report.u.iter().all(|v| v.is_finite()), "u {:?} for x {x}", report.u);
            assert!(report.sigma.iter().all(|v| v.is_finite()), "σ for x {x}");
            assert!(report.lyapunov.is_finite(), "V for x {x}");
            assert!(in_box(ctrl), "parameters left the box for x {x}");
            true
        }
        Err(error) => {
            let after = snapshot(ctrl);
            assert_eq!(bits(&after), bits(&before), "{error} changed the state for x {x}");
            assert_eq!(after.counters, before.counters);
            false
        }
    }
}

#[test]
fn a_huge_finite_measurement_is_refused_and_changes_nothing() {
    for (n, symmetric) in [(1, false), (2, false), (2, true)] {
        for projection in [Projection::Componentwise, Projection::Radial] {
            for gain in [1.0, 1e6] {
                let mut ctrl = controller(n, symmetric, projection, gain);
                let good = DMatrix::from_element(2, n, 0.3);
                for _ in 0..10 {
                    ctrl.step(&good, &reference(n, 0.0), 1e-3).unwrap();
                }
                for huge in [1e200, -1e200, 1e308, f64::MAX, -f64::MAX] {
                    let mut x = DMatrix::zeros(2, n);
                    x[(0, 0)] = huge;
                    let before = snapshot(&ctrl);
                    let error = ctrl.step(&x, &reference(n, 0.0), 1e-3).err();
                    assert!(matches!(error, Some(Error::Overflow(_))), "{huge}: {error:?}");
                    assert_eq!(bits(&snapshot(&ctrl)), bits(&before), "{huge} changed the state");
                    assert_eq!(ctrl.counters(), before.counters);
                    // Without σ and V the control itself may well be finite.
                    let mut twin = ctrl.clone();
                    match twin.evaluate(&x, &reference(n, 0.0)) {
                        Ok(u) => assert!(u.iter().all(|v| v.is_finite())),
                        Err(_) => assert_eq!(bits(&snapshot(&twin)), bits(&before), "evaluate({huge})"),
                    }
                }
                // The controller resumes as if nothing happened.
                let report = ctrl.step(&good, &reference(n, 0.0), 1e-3).unwrap();
                assert!(report.u.iter().all(|v| v.is_finite()));
                assert!(in_box(&ctrl));
            }
        }
    }
}

#[test]
fn a_rate_overflow_is_named_and_caught_before_any_write() {
    // Large gains with a moderate error: V and u are finite, R⁻¹ u σ is not.
    let mut ctrl = controller(1, false, Projection::Componentwise, 1e300);
    let x = DMatrix::from_column_slice(2, 1, &[1e5, 1e5]);
    let before = snapshot(&ctrl);
    let error = ctrl.step(&x, &reference(1, 0.0), 1e-3).err();
    assert!(
        matches!(error, Some(Error::Overflow(name)) if name.starts_with("adaptation rate")),
        "{error:?}"
    );
    assert_eq!(bits(&snapshot(&ctrl)), bits(&before));
}

/// A finite value anywhere in the range of f64: zero, subnormal, tiny, ordinary, huge, the extremes.
fn wide() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(-0.0),
        Just(f64::MAX),
        Just(-f64::MAX),
        Just(f64::MIN_POSITIVE),
        Just(5e-324),
        (-1074.0f64..1023.9, any::<bool>()).prop_map(|(e, negative)| {
            let v = 2f64.powf(e);
            if negative { -v } else { v }
        }),
        -3.0f64..3.0,
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Steps over the whole range of f64 in x, the reference and dt, mixed with ordinary steps: the contract of
    /// [`checked_step`] holds at every one, for both projections and the symmetric variant.
    #[test]
    fn the_step_is_total_and_atomic_over_the_whole_range(
        values in proptest::collection::vec(wide(), 40 * 9),
        symmetric in any::<bool>(),
        radial in any::<bool>(),
        gain in prop_oneof![Just(1.0), Just(1e8), Just(1e150)],
    ) {
        let projection = if radial { Projection::Radial } else { Projection::Componentwise };
        let mut ctrl = controller(2, symmetric, projection, gain);
        let mut rng = Rng(values.len() as u64 + 1);
        let mut ok = 0;
        for chunk in values.chunks_exact(9) {
            let (x, r) = if rng.uniform(0.0, 1.0) < 0.5 {
                (
                    DMatrix::from_fn(2, 2, |_, _| rng.uniform(-2.0, 2.0)),
                    Reference {
                        trajectory: DMatrix::from_fn(2, 2, |_, _| rng.uniform(-1.0, 1.0)),
                        feedforward: DVector::from_fn(2, |_, _| rng.uniform(-1.0, 1.0)),
                    },
                )
            } else {
                (
                    DMatrix::from_column_slice(2, 2, &chunk[0..4]),
                    Reference {
                        trajectory: DMatrix::from_column_slice(2, 2, &chunk[4..8]),
                        feedforward: DVector::from_column_slice(&chunk[7..9]),
                    },
                )
            };
            let dt = if rng.uniform(0.0, 1.0) < 0.8 { 1e-3 } else { chunk[8].abs().max(1e-300) };
            ok += usize::from(checked_step(&mut ctrl, &x, &r, dt));
        }
        prop_assert!(ok > 0);
    }
}

#[test]
fn a_missing_measurement_holds_the_control_and_resumes() {
    let mut ctrl = controller(2, false, Projection::Componentwise, 1.0);
    let good = DMatrix::from_element(2, 2, 0.3);
    let r = reference(2, 0.0);
    ctrl.step(&good, &r, 1e-3).unwrap();
    let mut dropout = good.clone();
    dropout[(1, 1)] = f64::NAN;
    // Without the option a NaN is an error, as always.
    assert_eq!(ctrl.step(&dropout, &r, 1e-3).err(), Some(Error::NonFinite("x")));

    let before = snapshot(&ctrl);
    let options = StepOptions {
        on_missing: Some(Hold::Last),
        ..StepOptions::default()
    };
    let report = ctrl.step_with(&dropout, &r, 1e-3, &options).unwrap();
    assert!(!report.measured && !report.adapted);
    assert_eq!(report.u.as_slice(), before.control.as_slice());
    let after = snapshot(&ctrl);
    assert_eq!(after.parameters, before.parameters);
    assert_eq!(after.strengths, before.strengths);
    assert_eq!(
        (after.counters.steps, after.counters.missing, after.counters.adaptations),
        (before.counters.steps + 1, 1, before.counters.adaptations)
    );
    // The explicit call, with the safe value.
    let held = ctrl.missing_step(Hold::Zero);
    assert!(held.u.iter().all(|&u| u == 0.0));
    assert_eq!(ctrl.counters().missing, 2);
    // Resuming: the same step as a twin that never lost the measurement.
    let mut twin = controller(2, false, Projection::Componentwise, 1.0);
    twin.step(&good, &r, 1e-3).unwrap();
    let resumed = ctrl.step(&good, &r, 1e-3).unwrap().u.clone();
    assert_eq!(resumed, twin.step(&good, &r, 1e-3).unwrap().u.clone());
    assert_eq!(ctrl.parameters(), twin.parameters());
}

#[test]
fn a_restore_of_the_observables_holds_the_original_control() {
    let mut ctrl = controller(2, false, Projection::Componentwise, 1.0);
    let x = DMatrix::from_column_slice(2, 2, &[0.9, -0.4, -0.2, 0.1]);
    let r = reference(2, 0.0);
    ctrl.step(&x, &r, 1e-3).unwrap();
    // A checkpoint restore: the parameters and counters, the strengths by evaluating at the last inputs (which
    // computes u with the adapted parameters), then the last step's observables.
    let mut twin = controller(2, false, Projection::Componentwise, 1.0);
    twin.set_parameters(ctrl.parameters().clone()).unwrap();
    twin.set_counters(ctrl.counters());
    twin.evaluate(&x, &r).unwrap();
    assert_ne!(twin.control(), ctrl.control());
    let (u, sigma): (Vec<f64>, Vec<f64>) = (
        ctrl.control().iter().copied().collect(),
        ctrl.sigma().iter().copied().collect(),
    );
    let before = snapshot(&twin);
    for (bad_u, bad_sigma, bad_v) in [
        (&u[..1], &sigma[..], 0.0),
        (&u[..], &sigma[..1], 0.0),
        (&[f64::NAN, 0.0][..], &sigma[..], 0.0),
        (&u[..], &[0.0, f64::INFINITY][..], 0.0),
        (&u[..], &sigma[..], f64::NAN),
        (&u[..], &sigma[..], -1.0),
    ] {
        assert!(twin.restore_observables(bad_u, bad_sigma, bad_v).is_err());
        assert_eq!(snapshot(&twin), before);
    }
    twin.restore_observables(&u, &sigma, ctrl.lyapunov()).unwrap();
    assert_eq!(snapshot(&twin), snapshot(&ctrl));
    let (a, b) = (ctrl.missing_step(Hold::Last), twin.missing_step(Hold::Last));
    assert_eq!((a.u, a.sigma, a.lyapunov), (b.u, b.sigma, b.lyapunov));
    let (a, b) = (
        ctrl.step(&x, &r, 1e-3).unwrap().u.clone(),
        twin.step(&x, &r, 1e-3).unwrap().u.clone(),
    );
    assert_eq!(a, b);
    assert_eq!(ctrl.parameters(), twin.parameters());
}

#[test]
fn input_limits_limit_u_and_pause_the_saturated_channel() {
    let r = reference(2, 0.0);
    let x = DMatrix::from_column_slice(2, 2, &[0.9, -0.4, -0.2, 0.1]);
    // Infinite limits are no limits: the step is the paper's, bit for bit.
    let unlimited = DVector::from_element(2, f64::INFINITY);
    let (mut plain, mut limited) = (
        controller(2, false, Projection::Componentwise, 1.0),
        controller(2, false, Projection::Componentwise, 1.0),
    );
    for _ in 0..20 {
        let u = plain.step(&x, &r, 1e-3).unwrap().u.clone();
        let options = StepOptions {
            input_limits: Some(&unlimited),
            ..StepOptions::default()
        };
        let report = limited.step_with(&x, &r, 1e-3, &options).unwrap();
        assert_eq!((report.u, report.saturated), (&u, 0));
    }
    assert_eq!(plain.parameters(), limited.parameters());

    // Limits below |u|: u is limited and counted; the paused channel's parameters hold still.
    let mut ctrl = controller(2, false, Projection::Componentwise, 1.0);
    let free = ctrl.evaluate(&x, &r).unwrap().clone();
    assert!(free[0].abs() > 0.01 && free[1].abs() > 1e-3, "{free}");
    let limits = DVector::from_column_slice(&[0.5 * free[0].abs(), 10.0 * free[1].abs()]);
    let before = ctrl.parameters().clone();
    let options = StepOptions {
        input_limits: Some(&limits),
        ..StepOptions::default()
    };
    let report = ctrl.step_with(&x, &r, 1e-3, &options).unwrap();
    assert_eq!(report.saturated, 1);
    assert_eq!(report.u[0], limits[0] * free[0].signum());
    assert!(report.adapted);
    let after = ctrl.parameters();
    assert_eq!(
        after.theta_c.column(0),
        before.theta_c.column(0),
        "subsystem 0 is paused"
    );
    assert_ne!(after.theta_c.column(1), before.theta_c.column(1), "subsystem 1 adapts");
    assert_eq!(ctrl.counters().saturated, 1);

    // Pausing everything, or only using the limited input in the regressor.
    let mut all = controller(2, false, Projection::Componentwise, 1.0);
    let before = all.parameters().clone();
    let options = StepOptions {
        input_limits: Some(&limits),
        saturation: Saturation::PauseAll,
        ..StepOptions::default()
    };
    assert!(!all.step_with(&x, &r, 1e-3, &options).unwrap().adapted);
    assert_eq!(all.parameters(), &before);
    let mut regressor = controller(2, false, Projection::Componentwise, 1.0);
    let options = StepOptions {
        input_limits: Some(&limits),
        saturation: Saturation::Regressor,
        ..StepOptions::default()
    };
    regressor.step_with(&x, &r, 1e-3, &options).unwrap();
    assert_ne!(regressor.parameters().theta_c.column(0), before.theta_c.column(0));

    // Limits that are not one positive value per subsystem are rejected by name, changing nothing.
    let before = snapshot(&ctrl);
    for bad in [
        DVector::from_column_slice(&[1.0, 0.0]),
        DVector::from_column_slice(&[f64::NAN, 1.0]),
    ] {
        let options = StepOptions {
            input_limits: Some(&bad),
            ..StepOptions::default()
        };
        assert!(matches!(
            ctrl.step_with(&x, &r, 1e-3, &options).err(),
            Some(Error::OutOfRange {
                name: "input_limits",
                ..
            })
        ));
    }
    let short = DVector::from_element(1, 1.0);
    let options = StepOptions {
        input_limits: Some(&short),
        ..StepOptions::default()
    };
    assert!(matches!(
        ctrl.step_with(&x, &r, 1e-3, &options).err(),
        Some(Error::Dimension { .. })
    ));
    assert_eq!(bits(&snapshot(&ctrl)), bits(&before));
}

#[test]
fn the_cascade_view_changes_nothing() {
    let mut ctrl = controller(2, false, Projection::Componentwise, 1.0);
    let r = reference(2, 0.1);
    ctrl.step(&DMatrix::from_element(2, 2, 0.3), &r, 1e-3).unwrap();
    let before = snapshot(&ctrl);
    ctrl.cascade(&DMatrix::from_element(2, 2, -0.7), &r).unwrap();
    assert_eq!(bits(&snapshot(&ctrl)), bits(&before));
}

/// The pendulum-sized controller in f32, built as a user would with the builder.
fn single_precision(projection: Projection) -> Controller<f32, Dyn, Dyn, Dyn, Dyn, Dyn> {
    let shape = Shape::TypeIII { b: 2.0_f32 };
    let labels: Vec<Membership<f32>> = [-1.0_f32, -0.5, 0.0, 0.5, 1.0]
        .iter()
        .map(|&c| Membership::lr(c, 0.5, 0.5, shape).unwrap())
        .collect();
    let rule_base = GridRuleBase::new(&[0, 1], &[&labels[..], &labels[..]]).unwrap();
    Design::builder(rule_base, DMatrix::from_column_slice(2, 1, &[10.0_f32, 100.0]))
        .gain_centres(50.0)
        .gain_spreads(10.0)
        .gain_credits(1.0)
        .bound_centres(15.0)
        .bound_spreads(6.0)
        .bound_credits(2.0)
        .deadzone(0.0)
        .projection(projection)
        .adapt_spreads(true)
        .controller()
        .unwrap()
}

/// A finite f32 anywhere in its range.
fn wide32() -> impl Strategy<Value = f32> {
    prop_oneof![
        Just(0.0_f32),
        Just(f32::MAX),
        Just(-f32::MAX),
        Just(1e-45_f32),
        (-149.0f32..127.9, any::<bool>()).prop_map(|(e, negative)| {
            let v = 2f32.powf(e);
            if negative { -v } else { v }
        }),
        -3.0f32..3.0,
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// In f32 the range ends at 3.4e38, so overflow comes early: the same contract as in f64.
    #[test]
    fn the_f32_step_is_total_and_atomic_over_the_whole_range(
        values in proptest::collection::vec(wide32(), 30 * 5),
        radial in any::<bool>(),
    ) {
        let projection = if radial { Projection::Radial } else { Projection::Componentwise };
        let mut ctrl = single_precision(projection);
        let b = ctrl.design().settings().bounds;
        let mut ok = 0;
        for (k, chunk) in values.chunks_exact(5).enumerate() {
            // Every other step ordinary, so that the wide ones meet adapted parameters.
            let ordinary: Vec<f32> = chunk.iter().map(|v| v.clamp(-2.0, 2.0)).collect();
            let chunk = if k % 2 == 0 { &ordinary[..] } else { chunk };
            let x = DMatrix::from_column_slice(2, 1, &chunk[0..2]);
            let r = Reference {
                trajectory: DMatrix::from_column_slice(2, 1, &chunk[2..4]),
                feedforward: DVector::from_element(1, chunk[4]),
            };
            let (before, counters, control) = (ctrl.parameters().clone(), ctrl.counters(), ctrl.control().clone());
            match ctrl.step(&x, &r, 1e-3) {
                Ok(report) => {
                    ok += 1;
                    prop_assert!(report.u.iter().chain(report.sigma.iter()).all(|v| v.is_finite()));
                    prop_assert!(report.lyapunov.is_finite());
                    let p = ctrl.parameters();
                    prop_assert!(p.theta_c.iter().all(|v| v.abs() <= b.centres + b.boundary_layer));
                    prop_assert!(p.theta_a.iter().all(|v| v.abs() <= b.spreads + b.boundary_layer));
                    prop_assert!(p.omega.iter().all(|v| v.abs() <= b.credits + b.boundary_layer));
                }
                Err(_) => {
                    prop_assert_eq!(ctrl.parameters(), &before);
                    prop_assert_eq!(ctrl.counters(), counters);
                    prop_assert_eq!(ctrl.control(), &control);
                }
            }
        }
        prop_assert!(ok >= 15, "{ok} steps succeeded");
    }
}
