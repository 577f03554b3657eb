//! One implementation over scalars and sizes: fixed-size (`Const`) and runtime-size (`Dyn`) systems agree bit for
//! bit, and `f32` agrees with `f64` within single precision.

use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, Dyn, OVector, U1};
use nfcore::{FuzzySystem, GridRuleBase, Membership, OutputGrid, Real, Shape};

/// Two inputs with 3 and 2 labels (the robot's label kinds and LR sets), 6 rules with skewed consequents.
fn system<T, K, L, M>() -> FuzzySystem<T, K, L, M>
where
    T: Real,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: Allocator<K> + Allocator<L> + Allocator<M>,
{
    let t = T::lit;
    let x = [
        Membership::sigmoid_falling(t(-1.0), t(5.0)).expect("valid label"),
        Membership::gaussian(t(0.0), t(0.7)).expect("valid label"),
        Membership::sigmoid_rising(t(1.0), t(5.0)).expect("valid label"),
    ];
    let y = [
        Membership::lr(t(-0.5), t(0.8), t(1.1), Shape::TypeIII { b: t(2.0) }).expect("valid label"),
        Membership::lr(t(0.5), t(1.2), t(0.6), Shape::TypeIII { b: t(2.0) }).expect("valid label"),
    ];
    let rule_base = GridRuleBase::<T, K, L, M>::new(&[1, 0], &[&x, &y]).expect("valid rule base");
    let m = rule_base.rules_dim();
    let column = |values: [f64; 6]| OVector::<T, M>::from_iterator_generic(m, U1, values.into_iter().map(t));
    FuzzySystem::new(
        rule_base,
        column([-4.0, -1.5, 0.5, 1.0, 2.5, 4.5]),
        column([1.0, 0.5, 2.0, 1.5, 0.8, 1.2]),
        column([0.6, 1.5, 1.0, 0.4, 1.6, 1.2]),
        Shape::TypeIII { b: t(2.0) },
        column([1.0, 0.7, 1.3, 0.9, 1.1, 0.6]),
        column([0.5, 1.0, 1.5, 0.8, 1.2, 2.0]),
    )
    .expect("valid system")
}

/// A 9 × 9 sweep of states over [−2, 2]², state = (s_0, s_1).
fn states() -> impl Iterator<Item = [f64; 2]> {
    (0..81).map(|k| [-2.0 + 0.5 * f64::from(k % 9), -2.0 + 0.5 * f64::from(k / 9)])
}

/// Every output of one system for one state: the firing strengths, then (10), (9), (11).
fn outputs<T, K, L, M>(system: &FuzzySystem<T, K, L, M>, state: &[T], grid: &OutputGrid<T>) -> ([T; 6], [T; 3])
where
    T: Real,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: Allocator<K> + Allocator<L> + Allocator<M>,
{
    let mut strengths = [T::zero(); 6];
    let average = system.centre_average(state, &mut strengths).expect("a rule fires");
    let area = system
        .centre_of_area(state, &mut strengths, grid)
        .expect("a rule fires");
    let max = system.max_criterion(state, &mut strengths, grid).expect("a rule fires");
    (strengths, [average, area, max])
}

#[test]
fn fixed_and_runtime_sizes_agree_bit_for_bit() {
    let fixed64 = system::<f64, Const<2>, Const<5>, Const<6>>();
    let dynamic64 = system::<f64, Dyn, Dyn, Dyn>();
    let fixed32 = system::<f32, Const<2>, Const<5>, Const<6>>();
    let dynamic32 = system::<f32, Dyn, Dyn, Dyn>();
    let grid64 = OutputGrid::new(-12.0, 12.0, 2001).unwrap();
    let grid32 = OutputGrid::new(-12.0_f32, 12.0, 2001).unwrap();
    for state in states() {
        let state32 = state.map(|s| s as f32);
        let (a, b) = (outputs(&fixed64, &state, &grid64), outputs(&dynamic64, &state, &grid64));
        assert_eq!(
            a.0.map(f64::to_bits),
            b.0.map(f64::to_bits),
            "f64 strengths at {state:?}"
        );
        assert_eq!(a.1.map(f64::to_bits), b.1.map(f64::to_bits), "f64 outputs at {state:?}");
        let (a, b) = (
            outputs(&fixed32, &state32, &grid32),
            outputs(&dynamic32, &state32, &grid32),
        );
        assert_eq!(
            a.0.map(f32::to_bits),
            b.0.map(f32::to_bits),
            "f32 strengths at {state:?}"
        );
        assert_eq!(a.1.map(f32::to_bits), b.1.map(f32::to_bits), "f32 outputs at {state:?}");
    }
}

/// f32 against f64 on the same inputs: strengths within 1e-6, centre average and centre of area within
/// 1e-5 (1 + |u|), about a hundred single-precision roundings (the compensated sums keep the 2001-point centre
/// of area at that level). The mean of maxima moves by whole grid points
/// when a plateau edge rounds the other way, so it is compared to within one resolution h, and only where the
/// strongest rule leads the next by 1 % (elsewhere the maximum may change rule).
#[test]
fn single_and_double_precision_agree() {
    let system64 = system::<f64, Const<2>, Const<5>, Const<6>>();
    let system32 = system::<f32, Const<2>, Const<5>, Const<6>>();
    let grid64 = OutputGrid::new(-12.0, 12.0, 2001).unwrap();
    let grid32 = OutputGrid::new(-12.0_f32, 12.0, 2001).unwrap();
    let mut compared_max = 0;
    for state in states() {
        let (strengths64, u64) = outputs(&system64, &state, &grid64);
        let (strengths32, u32) = outputs(&system32, &state.map(|s| s as f32), &grid32);
        for (a, b) in strengths64.iter().zip(strengths32) {
            assert!((a - f64::from(b)).abs() < 1e-6, "strengths at {state:?}: {a} vs {b}");
        }
        for k in 0..2 {
            let tolerance = 1e-5 * (1.0 + u64[k].abs());
            assert!(
                (u64[k] - f64::from(u32[k])).abs() < tolerance,
                "output {k} at {state:?}: {u64:?} vs {u32:?}"
            );
        }
        let mut weights: Vec<f64> = strengths64
            .iter()
            .zip(system64.stage_two_credits().iter())
            .map(|(a, w)| a * w)
            .collect();
        weights.sort_by(|a, b| b.total_cmp(a));
        if weights[0] > 1.01 * weights[1] {
            compared_max += 1;
            assert!(
                (u64[2] - f64::from(u32[2])).abs() <= grid64.resolution(),
                "max at {state:?}"
            );
        }
    }
    assert!(
        compared_max >= 40,
        "only {compared_max} states have a clear strongest rule"
    );
}
