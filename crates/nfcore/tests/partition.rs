//! Fact 1, (20): labels that form complementary partitions give firing strengths that sum to one.
//!
//! On each input, label `l`'s right spread equals label `l + 1`'s left spread (the gap between their centres),
//! with a shape that satisfies `L(x) + L(1 − x) = 1` on `[0, 1]`: the TYPE I triangle (`b = 1`, 50 % overlap) or
//! the TYPE IV smoothstep. The degrees of one input then sum to one between its outermost centres, and the
//! product T-norm carries that to the grid: `Σ_j A^j(s) = Π_k Σ_l A_k^l(s_k) = 1`.

use nalgebra::{DVector, Dyn};
use nfcore::{FuzzySystem, GridRuleBase, Membership, Real, Shape};
use proptest::prelude::*;

/// One input's partition: the first centre, the gaps between centres, the outer spreads, and where in
/// `[first, last]` centre the state lies (a fraction).
#[derive(Clone, Debug)]
struct Partition {
    first: f64,
    gaps: Vec<f64>,
    outer: (f64, f64),
    at: f64,
}

impl Partition {
    fn centres(&self) -> Vec<f64> {
        let mut centre = self.first;
        let mut centres = vec![centre];
        for gap in &self.gaps {
            centre += gap;
            centres.push(centre);
        }
        centres
    }

    fn labels<T: Real>(&self, shape: Shape<T>) -> Vec<Membership<T>> {
        let centres = self.centres();
        (0..centres.len())
            .map(|l| {
                let left = if l == 0 { self.outer.0 } else { self.gaps[l - 1] };
                let right = self.gaps.get(l).copied().unwrap_or(self.outer.1);
                Membership::lr(T::lit(centres[l]), T::lit(left), T::lit(right), shape).expect("valid label")
            })
            .collect()
    }

    /// The state, `at` of the way from the first to the last centre.
    fn state(&self) -> f64 {
        let centres = self.centres();
        let (first, last) = (centres[0], centres[centres.len() - 1]);
        (first + self.at * (last - first)).clamp(first, last)
    }
}

fn partition() -> impl Strategy<Value = Partition> {
    (
        -5.0..5.0,
        proptest::collection::vec(0.1..2.0, 1..=3),
        (0.1..2.0, 0.1..2.0),
        0.0..=1.0,
    )
        .prop_map(|(first, gaps, outer, at)| Partition { first, gaps, outer, at })
}

fn complementary_shape() -> impl Strategy<Value = Shape<f64>> {
    prop_oneof![
        Just(Shape::TypeI { b: 1.0 }),
        Just(Shape::TypeIV {
            a3: 2.0,
            a2: -3.0,
            a1: 0.0
        }),
    ]
}

fn rule_base<T: Real>(partitions: &[Partition], shape: Shape<T>) -> GridRuleBase<T, Dyn, Dyn, Dyn> {
    let labels: Vec<Vec<Membership<T>>> = partitions.iter().map(|p| p.labels(shape)).collect();
    let views: Vec<&[Membership<T>]> = labels.iter().map(Vec::as_slice).collect();
    let inputs: Vec<usize> = (0..partitions.len()).collect();
    GridRuleBase::new(&inputs, &views).expect("valid rule base")
}

fn shape_as_f32(shape: Shape<f64>) -> Shape<f32> {
    match shape {
        Shape::TypeI { b } => Shape::TypeI { b: b as f32 },
        Shape::TypeIV { a3, a2, a1 } => Shape::TypeIV {
            a3: a3 as f32,
            a2: a2 as f32,
            a1: a1 as f32,
        },
        _ => unreachable!("only complementary shapes are drawn"),
    }
}

proptest! {
    /// (20) for K = 1..4 inputs of 2..4 labels, in f64 to 1e-12 and in f32 to 1e-5.
    #[test]
    fn firing_strengths_of_complementary_partitions_sum_to_one(
        shape in complementary_shape(),
        partitions in proptest::collection::vec(partition(), 1..=4),
    ) {
        let state: Vec<f64> = partitions.iter().map(Partition::state).collect();
        let base = rule_base(&partitions, shape);
        let mut strengths = vec![0.0; base.rules()];
        base.firing_strengths(&state, &mut strengths).unwrap();
        let total: f64 = strengths.iter().sum();
        prop_assert!((total - 1.0).abs() < 1e-12, "sum {total}");

        let base32 = rule_base(&partitions, shape_as_f32(shape));
        let state32: Vec<f32> = state.iter().map(|&s| s as f32).collect();
        let mut strengths32 = vec![0.0_f32; base32.rules()];
        base32.firing_strengths(&state32, &mut strengths32).unwrap();
        let total32: f32 = strengths32.iter().sum();
        prop_assert!((total32 - 1.0).abs() < 1e-5, "f32 sum {total32}");
    }

    /// Beyond the outermost centre the outer label falls off and nothing makes up for it: half an outer spread
    /// out on the first input, where `L(½) = ½` for both shapes, the sum is ½ (1e-12).
    #[test]
    fn outside_the_outermost_centres_the_sum_falls_below_one(
        shape in complementary_shape(),
        partitions in proptest::collection::vec(partition(), 1..=4),
    ) {
        let mut state: Vec<f64> = partitions.iter().map(Partition::state).collect();
        let last = *partitions[0].centres().last().unwrap();
        state[0] = last + 0.5 * partitions[0].outer.1;
        let base = rule_base(&partitions, shape);
        let mut strengths = vec![0.0; base.rules()];
        base.firing_strengths(&state, &mut strengths).unwrap();
        let total: f64 = strengths.iter().sum();
        prop_assert!((total - 0.5).abs() < 1e-12, "sum {total}");
    }

    /// With the partition of unity and ω = 1 the centre average (10) needs no normalisation:
    /// `u = Σ_j A^j c̃^j` (1e-12 relative), the Takagi-Sugeno form the error rule base relies on.
    #[test]
    fn centre_average_over_a_partition_of_unity_is_an_unnormalised_sum(
        shape in complementary_shape(),
        partitions in proptest::collection::vec(partition(), 1..=3),
        seed in proptest::collection::vec((-5.0..5.0, 0.2..2.0, 0.2..2.0, 0.5..2.0), 64),
    ) {
        let state: Vec<f64> = partitions.iter().map(Partition::state).collect();
        let base = rule_base(&partitions, shape);
        let m = base.rules();
        let column = |f: fn(&(f64, f64, f64, f64)) -> f64| DVector::from_iterator(m, seed.iter().cycle().take(m).map(f));
        let system = FuzzySystem::new(
            base,
            column(|p| p.0),
            column(|p| p.1),
            column(|p| p.2),
            Shape::TypeIII { b: 2.0 },
            column(|p| p.3),
            DVector::from_element(m, 1.0),
        )
        .unwrap();
        let mut strengths = vec![0.0; m];
        let u = system.centre_average(&state, &mut strengths).unwrap();
        let sum: f64 = strengths
            .iter()
            .enumerate()
            .filter(|&(_, &a)| a > 0.0)
            .map(|(j, &a)| a * system.lmom_location(j, a).unwrap())
            .sum();
        prop_assert!((u - sum).abs() < 1e-12 * (1.0 + sum.abs()), "{u} vs {sum}");
    }
}
