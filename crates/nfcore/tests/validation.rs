//! Sizes checked before allocating, designs validated the same way on every path, and finite-in, finite-out
//! outside the control step: each case would abort, hang or return NaN without its check.

mod common;

use common::{dyn_design, labels, lyapunov_p, settings};
use nalgebra::{DMatrix, DVector, Dyn, Matrix2, OMatrix, OVector, U1, Vector2};
use nfcore::init::{Fit, fit_credits};
use nfcore::limits::{MAX_GRID_POINTS, MAX_ORDER, MAX_RULES};
use nfcore::riccati::{
    check_solution, check_subsystem_solutions, companion, input_vector, solve, subsystem_solutions, try_input_vector,
};
use nfcore::{Design, Error, FuzzySystem, GridRuleBase, Membership, OutputGrid, Projection, Shape};
use proptest::prelude::*;

#[test]
fn sizes_beyond_the_ceilings_are_rejected_before_allocating() {
    // 40 inputs with 2 labels each: 2⁴⁰ rules.
    let two = [
        Membership::gaussian(0.0, 1.0).unwrap(),
        Membership::gaussian(1.0, 1.0).unwrap(),
    ];
    let inputs: Vec<usize> = (0..40).collect();
    let sets: Vec<&[Membership<f64>]> = inputs.iter().map(|_| &two[..]).collect();
    match GridRuleBase::<f64, Dyn, Dyn, Dyn>::new(&inputs, &sets) {
        Err(Error::OutOfRange { value, max, .. }) => {
            assert_eq!((value, max), (2f64.powi(40), MAX_RULES as f64));
        }
        other => panic!("{other:?}"),
    }
    // 20 inputs with 2 labels is the ceiling itself.
    assert!(GridRuleBase::<f64, Dyn, Dyn, Dyn>::new(&inputs[..20], &sets[..20]).is_ok());
    assert!(GridRuleBase::<f64, Dyn, Dyn, Dyn>::new(&inputs[..21], &sets[..21]).is_err());

    // The order of the error dynamics.
    assert!(matches!(
        try_input_vector::<f64, _>(Dyn(1 << 40)),
        Err(Error::OutOfRange { .. })
    ));
    assert!(matches!(
        try_input_vector::<f64, _>(Dyn(1 << 62)),
        Err(Error::OutOfRange { .. })
    ));
    assert_eq!(try_input_vector::<f64, _>(Dyn(3)).unwrap(), input_vector(Dyn(3)));
    let long = DVector::from_element(100_000, 1.0);
    assert!(matches!(companion(&long), Err(Error::OutOfRange { .. })));
    assert!(companion(&DVector::from_element(MAX_ORDER, 1.0)).is_ok());
    assert!(matches!(
        subsystem_solutions(&DMatrix::from_element(100_000, 1, 1.0), &DMatrix::identity(2, 2), 0.5),
        Err(Error::OutOfRange { .. })
    ));

    // A numerical defuzzifier on 2⁴⁰ points is refused, not run for hours.
    assert!(matches!(
        OutputGrid::new(-1.0, 1.0, 1usize << 40),
        Err(Error::OutOfRange { .. })
    ));
    let shape = Shape::TypeIII { b: 2.0 };
    let rule_base = GridRuleBase::<f64, Dyn, Dyn, Dyn>::new(&[0, 1], &[&labels(0.5)[..], &labels(0.5)[..]]).unwrap();
    let ones = DVector::from_element(25, 1.0);
    let system = FuzzySystem::with_unit_credits(rule_base, ones.clone(), ones.clone(), ones, shape).unwrap();
    let grid = OutputGrid::new(-1.0, 1.0, MAX_GRID_POINTS).unwrap();
    let mut strengths = [0.0; 25];
    assert!(matches!(
        system.centre_of_area(&[0.1, 0.2], &mut strengths, &grid),
        Err(Error::OutOfRange { .. })
    ));
    assert!(matches!(
        system.max_criterion(&[0.1, 0.2], &mut strengths, &grid),
        Err(Error::OutOfRange { .. })
    ));
    let fine = OutputGrid::new(-1.0, 1.0, 10_001).unwrap();
    assert!(system.centre_of_area(&[0.1, 0.2], &mut strengths, &fine).is_ok());

    // Parameters from slices: the sizes are checked before their products are formed.
    assert!(matches!(
        nfcore::Parameters::<f64, Dyn, Dyn>::from_slices(usize::MAX, 2, &[], &[], &[]),
        Err(Error::OutOfRange { .. })
    ));
}

/// A one-subsystem design of order 3 with the given α and P.
fn order_three(alpha: [f64; 3], p: DMatrix<f64>) -> nfcore::Result<Design<f64, Dyn, Dyn, Dyn, Dyn, Dyn>> {
    let set = labels(0.5);
    let rb = GridRuleBase::new(&[0], &[&set[..]])?;
    let dn = Dyn(1);
    let s = settings(0.0, Projection::Componentwise, false, 0.1);
    Design::new(
        OVector::from_element_generic(dn, U1, rb),
        Shape::TypeIII { b: 2.0 },
        OMatrix::from_column_slice_generic(Dyn(3), dn, &alpha),
        OVector::from_element_generic(dn, U1, p),
        nfcore::Gains {
            centres: DVector::from_element(1, 1.0),
            spreads: DVector::from_element(1, 1.0),
            credits: DMatrix::from_element(1, 1, 1.0),
        },
        s,
    )
}

#[test]
fn alpha_must_be_hurwitz_on_every_path() {
    // s³ + s² + s + 100: every coefficient positive, roots 1.96 ± 4.06j.
    let unstable = [100.0, 1.0, 1.0];
    match order_three(unstable, DMatrix::identity(3, 3)) {
        Err(Error::NotHurwitzRoot {
            name: "alpha",
            subsystem: 0,
            re,
            im,
        }) => {
            assert!((re - 1.96).abs() < 0.01 && (im - 4.06).abs() < 0.01, "{re} ± {im}j");
        }
        other => panic!("{other:?}"),
    }
    let q = DMatrix::identity(3, 3) * 10.0;
    assert!(matches!(
        subsystem_solutions(&DMatrix::from_column_slice(3, 1, &unstable), &q, 0.5),
        Err(Error::NotHurwitzRoot {
            name: "alpha",
            subsystem: 0,
            ..
        })
    ));
    // In the second subsystem: the index is reported.
    let alpha = DMatrix::from_column_slice(2, 2, &[100.0, 65.0, -1.0, 2.0]);
    assert!(matches!(
        subsystem_solutions(&alpha, &(DMatrix::identity(2, 2) * 10.0), 0.5),
        Err(Error::NotHurwitzRoot { subsystem: 1, .. })
    ));
    // A stable one of order 3 passes: (s + 1)(s + 2)(s + 3) = s³ + 6s² + 11s + 6.
    let stable = [6.0, 11.0, 6.0];
    let a = companion(&DVector::from_column_slice(&stable)).unwrap();
    let p = solve(&a, &input_vector(Dyn(3)), &q, 2.0).unwrap().p;
    assert!(order_three(stable, p).is_ok());
}

#[test]
fn a_given_riccati_p_must_solve_35_for_its_q_and_rho() {
    let alpha = Vector2::new(100.0_f64, 65.0);
    let (a, b) = (companion(&alpha).unwrap(), input_vector(nalgebra::U2));
    let q = Matrix2::identity() * 10.0;
    let solved = solve(&a, &b, &q, 0.5).unwrap();
    let residual = check_solution(&a, &b, &q, 0.5, &solved.p).unwrap();
    assert!(residual < 1e-12, "{residual}");
    // Rounded to four digits, as a design file written by hand: rejected with its residual.
    let rounded = solved.p.map(|v: f64| (v * 1e4).round() / 1e4);
    match check_solution(&a, &b, &q, 0.5, &rounded) {
        Err(Error::Residual {
            residual, tolerance, ..
        }) => assert!(residual > tolerance && residual < 1e-2),
        other => panic!("{other:?}"),
    }
    // The right P for another ρ, or a Lyapunov P (a solution of (35) without the ρ term), is not a solution.
    let other = solve(&a, &b, &q, 2.0).unwrap().p;
    assert!(matches!(
        check_solution(&a, &b, &q, 0.5, &other),
        Err(Error::Residual { .. })
    ));
    let lyapunov = lyapunov_p([100.0, 65.0], 10.0);
    assert!(matches!(
        check_solution(&a, &b, &q, 0.5, &lyapunov),
        Err(Error::Residual { .. })
    ));
    // Not symmetric, not positive definite, not finite.
    let mut skew = solved.p;
    skew[(0, 1)] += 1.0;
    assert!(matches!(
        check_solution(&a, &b, &q, 0.5, &skew),
        Err(Error::Inconsistent(_))
    ));
    assert!(matches!(
        check_solution(&a, &b, &q, 0.5, &(-solved.p)),
        Err(Error::Inconsistent(_))
    ));
    assert_eq!(
        check_solution(&a, &b, &q, 0.5, &(solved.p * f64::NAN)),
        Err(Error::NonFinite("riccati P"))
    );
    // Per subsystem, with the index.
    let alphas = DMatrix::from_column_slice(2, 2, &[100.0, 65.0, 100.0, 65.0]);
    let q = DMatrix::identity(2, 2) * 10.0;
    let good = DMatrix::from_column_slice(2, 2, solved.p.as_slice());
    let bad = DMatrix::from_column_slice(2, 2, rounded.as_slice());
    assert!(check_subsystem_solutions(&alphas, &q, 0.5, &DVector::from_vec(vec![good.clone(), good.clone()])).is_ok());
    assert!(matches!(
        check_subsystem_solutions(&alphas, &q, 0.5, &DVector::from_vec(vec![good, bad])),
        Err(Error::Residual { subsystem: 1, .. })
    ));
}

#[test]
fn shapes_and_labels_are_finite_in_finite_out() {
    let shapes = [
        Shape::TypeI { b: 1.5 },
        Shape::TypeII { b: 2.0 },
        Shape::TypeIII { b: 2.0 },
        Shape::TypeIII { b: 0.5 },
        Shape::TypeIV {
            a3: 2.0,
            a2: -3.0,
            a1: 0.0,
        },
    ];
    for shape in shapes {
        assert!(shape.inverse(f64::NAN).is_nan(), "{shape:?}");
        assert!(shape.eval(f64::NAN).is_nan(), "{shape:?}");
        assert!(shape.spread_regressor(f64::NAN).is_nan(), "{shape:?}");
        assert_eq!(shape.try_inverse(f64::NAN), Err(Error::NonFinite("level")));
        assert!(matches!(
            shape.try_inverse(1.5),
            Err(Error::OutOfRange { name: "level", .. })
        ));
        assert!(matches!(
            shape.try_spread_regressor(-0.1),
            Err(Error::OutOfRange { .. })
        ));
        assert_eq!(shape.try_eval(f64::NAN), Err(Error::NonFinite("x")));
        assert_eq!(shape.eval(f64::INFINITY), 0.0);
        assert_eq!(shape.try_eval(0.0), Ok(1.0));
    }
    let labels = [
        Membership::lr(0.0, 1.0, 2.0, Shape::TypeIII { b: 2.0 }).unwrap(),
        Membership::gaussian(0.6, 1.0).unwrap(),
        Membership::sigmoid_falling(-1.0, 5.0).unwrap(),
        Membership::sigmoid_rising(1.0, 5.0).unwrap(),
    ];
    for label in labels {
        assert!(label.degree(f64::NAN).is_nan());
        assert_eq!(label.try_degree(f64::NAN), Err(Error::NonFinite("s")));
    }
}

/// A finite value anywhere in the range of f64.
fn wide() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(f64::MAX),
        Just(-f64::MAX),
        Just(5e-324),
        (-1074.0f64..1023.9, any::<bool>()).prop_map(|(e, negative)| if negative {
            -(2f64.powf(e))
        } else {
            2f64.powf(e)
        }),
    ]
}

proptest! {
    /// Every degree of every label kind lies in [0, 1] for any finite input, and every shape's inverse and spread
    /// regressor of a level in [0, 1] is a number (finite but for the documented ends).
    #[test]
    fn degrees_are_in_the_unit_interval_over_the_whole_range(
        s in wide(),
        centre in wide(),
        spread in 3.0e-154f64..2.9e138, // LrSet's range of spreads
        level in prop_oneof![Just(0.0), Just(1.0), Just(5e-324), 0.0f64..=1.0],
    ) {
        let shape = Shape::TypeIII { b: 2.0 };
        for label in [
            Membership::lr(centre, spread, spread, shape).unwrap(),
            Membership::lr(centre, spread, spread, Shape::TypeI { b: 1.0 }).unwrap(),
            Membership::gaussian(centre, spread).unwrap(),
            Membership::sigmoid_falling(centre, spread).unwrap(),
            Membership::sigmoid_rising(centre, spread).unwrap(),
        ] {
            let degree = label.try_degree(s).unwrap();
            prop_assert!((0.0..=1.0).contains(&degree), "{label:?} at {s}: {degree}");
        }
        for shape in [Shape::TypeI { b: 1.5 }, Shape::TypeII { b: 2.0 }, Shape::TypeIII { b: 2.0 }, Shape::TypeIII { b: 3.0 }] {
            let x = shape.try_inverse(level).unwrap();
            prop_assert!(!x.is_nan() && x >= 0.0, "{shape:?} inverse({level}) = {x}");
            let r = shape.try_spread_regressor(level).unwrap();
            prop_assert!(r.is_finite() && r >= 0.0, "{shape:?} regressor({level}) = {r}");
        }
    }

    /// The credit fit of (§6.2) over G0 of any size: finite credits within the bound and a finite residual that
    /// measures the misfit (not 0 when G0 is far out of reach).
    #[test]
    fn credit_fits_are_finite_over_the_whole_range(scale in wide()) {
        let design = dyn_design(1, &[0, 1], [100.0, 65.0], settings(0.0, Projection::Componentwise, false, 0.1));
        let states: Vec<f64> = (0..12).map(|k| f64::from(k) * 0.1 - 0.6).collect();
        let g0: Vec<f64> = (0..6).map(|k| scale * (0.5 + 0.05 * f64::from(k))).collect();
        for fit in [Fit::MinimumNorm { tolerance: 1e-12 }, Fit::Ridge { lambda: 1e-6 }] {
            let result = fit_credits(&design, &states, &g0, fit).unwrap();
            let bound = design.settings().bounds.credits;
            prop_assert!(result.omega.iter().all(|w| w.is_finite() && w.abs() <= bound));
            prop_assert!(result.rms_residual.is_finite() && result.max_residual.is_finite());
            if scale.abs() > 1e3 {
                prop_assert!(result.max_residual > 0.25 * scale.abs(), "{} for G0 ~ {scale}", result.max_residual);
                prop_assert!(result.clipped > 0);
            }
        }
    }
}
