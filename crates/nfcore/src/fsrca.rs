//! The fuzzy system with two-stage rule credit assignment, FS-RCA (§3, §4.1; docs/design.md §2), as a standalone
//! multi-input single-output system.
//!
//! Rule `j` of a [`GridRuleBase`] fires with the strength `A^j(s)` (product T-norm after a singleton fuzzifier,
//! A2, A4). Its consequent is an LR set with centre `c^j` and spreads `a_L^j`, `a_R^j`, reshaped by the stage-I
//! credit `β^j` (docs/design.md §2, the lost (22)); the LMOM implication (15)-(16) turns it into a singleton at `c̃^j`,
//! and the stage-II credit `ω^j` weighs the rule's recommendation (7).
//!
//! ```text
//! B̃^j(u) = L((c^j − u) / (β^j a_L^j))   for u ≤ c^j                                   (22), docs/design.md §2
//!          R((u − c^j) / (β^j a_R^j))   for u > c^j
//! c̃^j    = midpoint of {u : B̃^j(u) ≥ A^j} = c^j − β^j a_LR^j L⁻¹(A^j),  a_LR = (a_L − a_R)/2   (15)-(16), (23)
//! ```
//!
//! Three defuzzifiers:
//! - [`FuzzySystem::centre_average`], (10): the controller's, in closed form, here.
//! - [`FuzzySystem::centre_of_area`], (9), and [`FuzzySystem::max_criterion`], (11): numerical, on an
//!   [`OutputGrid`], in [`crate::defuzzifier`].
//!
//! Nothing here allocates: the caller lends the storage for the `m` firing strengths.
//!
//! ```
//! use nalgebra::{Const, Vector2};
//! use nfcore::{FuzzySystem, GridRuleBase, Membership, Shape};
//!
//! let shape = Shape::TypeI { b: 1.0 };
//! let labels = [Membership::lr(0.0, 1.0, 1.0, shape)?, Membership::lr(1.0, 1.0, 1.0, shape)?];
//! let rule_base = GridRuleBase::<f64, Const<1>, Const<2>, Const<2>>::new(&[0], &[&labels])?;
//! let system = FuzzySystem::with_unit_credits(
//!     rule_base,
//!     Vector2::new(-2.0, 4.0),
//!     Vector2::new(1.0, 1.0),
//!     Vector2::new(1.0, 1.0),
//!     Shape::TypeIII { b: 2.0 },
//! )?;
//! let mut strengths = [0.0; 2];
//! // A = (0.75, 0.25): u = 0.75 · (−2) + 0.25 · 4
//! let u = system.centre_average(&[0.25], &mut strengths)?;
//! assert!((u - (-0.5)).abs() < 1e-12);
//! # Ok::<(), nfcore::Error>(())
//! ```

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector};

pub use crate::defuzzifier::OutputGrid;
use crate::error::{Error, Result, finite, positive, same_size};
use crate::membership::Shape;
use crate::real::Real;
use crate::rule_base::GridRuleBase;

/// A multi-input single-output FS-RCA: a grid rule base, one LR consequent per rule with a shared shape, and the
/// two stages of rule credits (§3, §4.1).
///
/// `K`, `L`, `M` are the rule base's dimensions (inputs, labels in all, rules): `Const<_>` needs no heap, `Dyn`
/// needs the `alloc` feature.
#[derive(Clone, Debug, PartialEq)]
pub struct FuzzySystem<T, K, L, M>
where
    T: Real,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: Allocator<K> + Allocator<L> + Allocator<M>,
{
    rule_base: GridRuleBase<T, K, L, M>,
    /// Consequent centres `c^j`.
    centres: OVector<T, M>,
    /// Consequent left spreads `a_L^j`.
    left_spreads: OVector<T, M>,
    /// Consequent right spreads `a_R^j`.
    right_spreads: OVector<T, M>,
    /// The consequent shape `L = R`, shared by every rule.
    shape: Shape<T>,
    /// Stage-I credits `β^j`.
    stage_one_credits: OVector<T, M>,
    /// Stage-II credits `ω^j`.
    stage_two_credits: OVector<T, M>,
}

impl<T, K, L, M> FuzzySystem<T, K, L, M>
where
    T: Real,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: Allocator<K> + Allocator<L> + Allocator<M>,
{
    /// An FS-RCA over `rule_base` whose rule `j` recommends the LR set (`centres[j]`, `left_spreads[j]`,
    /// `right_spreads[j]`, `shape`), reshaped by the stage-I credit `stage_one_credits[j]` (β) and weighted by the
    /// stage-II credit `stage_two_credits[j]` (ω).
    ///
    /// # Errors
    /// [`Error::Dimension`] for a vector that is not `m` long; [`Error::NonFinite`] for a non-finite value;
    /// [`Error::NonPositive`] for a spread or β `≤ 0`; [`Error::OutOfRange`] for ω `< 0`; the errors of
    /// [`Shape::validate`]. Each names the parameter.
    pub fn new(
        rule_base: GridRuleBase<T, K, L, M>,
        centres: OVector<T, M>,
        left_spreads: OVector<T, M>,
        right_spreads: OVector<T, M>,
        shape: Shape<T>,
        stage_one_credits: OVector<T, M>,
        stage_two_credits: OVector<T, M>,
    ) -> Result<Self> {
        let m = rule_base.rules();
        check_centres(m, centres.as_slice())?;
        check_spreads("consequent left spreads a_L", m, left_spreads.as_slice())?;
        check_spreads("consequent right spreads a_R", m, right_spreads.as_slice())?;
        shape.validate()?;
        check_stage_one(m, stage_one_credits.as_slice())?;
        check_stage_two(m, stage_two_credits.as_slice())?;
        Ok(Self {
            rule_base,
            centres,
            left_spreads,
            right_spreads,
            shape,
            stage_one_credits,
            stage_two_credits,
        })
    }

    /// As [`Self::new`] with every credit `β^j = ω^j = 1`: the plain fuzzy system without credit assignment.
    ///
    /// # Errors
    /// As [`Self::new`].
    pub fn with_unit_credits(
        rule_base: GridRuleBase<T, K, L, M>,
        centres: OVector<T, M>,
        left_spreads: OVector<T, M>,
        right_spreads: OVector<T, M>,
        shape: Shape<T>,
    ) -> Result<Self> {
        let ones = centres.map(|_| T::one());
        Self::new(
            rule_base,
            centres,
            left_spreads,
            right_spreads,
            shape,
            ones.clone(),
            ones,
        )
    }

    /// The rule base.
    pub fn rule_base(&self) -> &GridRuleBase<T, K, L, M> {
        &self.rule_base
    }

    /// The number of rules `m`.
    pub fn rules(&self) -> usize {
        self.rule_base.rules()
    }

    /// The consequent centres `c^j`.
    pub fn centres(&self) -> &OVector<T, M> {
        &self.centres
    }

    /// The consequent left spreads `a_L^j`.
    pub fn left_spreads(&self) -> &OVector<T, M> {
        &self.left_spreads
    }

    /// The consequent right spreads `a_R^j`.
    pub fn right_spreads(&self) -> &OVector<T, M> {
        &self.right_spreads
    }

    /// The consequent shape `L = R`.
    pub fn shape(&self) -> Shape<T> {
        self.shape
    }

    /// The stage-I credits `β^j`.
    pub fn stage_one_credits(&self) -> &OVector<T, M> {
        &self.stage_one_credits
    }

    /// The stage-II credits `ω^j`.
    pub fn stage_two_credits(&self) -> &OVector<T, M> {
        &self.stage_two_credits
    }

    /// Replaces the consequent centres `c^j`; nothing changes on error.
    ///
    /// # Errors
    /// [`Error::Dimension`] unless `m` long, [`Error::NonFinite`] for a non-finite centre.
    pub fn set_centres(&mut self, centres: &[T]) -> Result<()> {
        check_centres(self.rules(), centres)?;
        self.centres.as_mut_slice().copy_from_slice(centres);
        Ok(())
    }

    /// Replaces the stage-I credits `β^j`; nothing changes on error.
    ///
    /// # Errors
    /// [`Error::Dimension`] unless `m` long, [`Error::NonFinite`] or [`Error::NonPositive`] for a β that is not
    /// finite and `> 0`.
    pub fn set_stage_one_credits(&mut self, credits: &[T]) -> Result<()> {
        check_stage_one(self.rules(), credits)?;
        self.stage_one_credits.as_mut_slice().copy_from_slice(credits);
        Ok(())
    }

    /// Replaces the stage-II credits `ω^j`; nothing changes on error.
    ///
    /// # Errors
    /// [`Error::Dimension`] unless `m` long, [`Error::NonFinite`] or [`Error::OutOfRange`] for an ω that is not
    /// finite and `≥ 0`.
    pub fn set_stage_two_credits(&mut self, credits: &[T]) -> Result<()> {
        check_stage_two(self.rules(), credits)?;
        self.stage_two_credits.as_mut_slice().copy_from_slice(credits);
        Ok(())
    }

    /// The firing strengths `A^j(s)` of the rules for the crisp input `state`, written to `strengths` (`m` long).
    ///
    /// # Errors
    /// [`Error::Dimension`] for a short `state` or a `strengths` that is not `m` long, [`Error::NonFinite`] if
    /// an entry of `state` that the rule base reads is not finite.
    pub fn firing_strengths(&self, state: &[T], strengths: &mut [T]) -> Result<()> {
        self.rule_base.firing_strengths(state, strengths)?;
        let read_finite = (0..self.rule_base.inputs())
            .filter_map(|k| self.rule_base.input_index(k))
            .all(|i| state.get(i).is_none_or(|s| s.is_finite()));
        if read_finite {
            Ok(())
        } else {
            Err(Error::NonFinite("state"))
        }
    }

    /// The stage-I reshaped consequent `B̃^j(u)` of rule `rule` (docs/design.md §2, the lost (22)); `None` if
    /// `rule ≥ m`.
    ///
    /// ```text
    /// B̃^j(u) = L((c^j − u) / (β^j a_L^j))   for u ≤ c^j,     R((u − c^j) / (β^j a_R^j))   otherwise
    /// ```
    ///
    /// A credit `β < 1` narrows the set (a more precise recommendation), `β > 1` broadens it.
    pub fn reshaped_consequent(&self, rule: usize, u: T) -> Option<T> {
        self.consequent(rule).map(|set| set.degree(self.shape, u))
    }

    /// The LMOM location `c̃^j` of rule `rule` fired with the strength `degree` (15)-(16), in closed form: the
    /// midpoint of the α-cut `{u : B̃^j(u) ≥ A}`, which runs from `c − β a_L L⁻¹(A)` to `c + β a_R L⁻¹(A)`.
    /// `None` if `rule ≥ m`.
    ///
    /// ```text
    /// c̃^j = c^j − β^j a_LR^j L⁻¹(A^j),     a_LR^j = (a_L^j − a_R^j) / 2                    (16), (23)
    /// ```
    ///
    /// `degree` is clamped to `[0, 1]`. For `A = 0` the rule does not fire and its α-cut is the whole line (or,
    /// for TYPE II and III, `L⁻¹(0) = ∞`): the location is then defined as the centre `c^j`. It carries no
    /// weight in any defuzzifier. A NaN degree gives NaN.
    pub fn lmom_location(&self, rule: usize, degree: T) -> Option<T> {
        self.consequent(rule).map(|set| set.lmom_location(self.shape, degree))
    }

    /// Centre-average defuzzification (10) with the LMOM locations (16), the controller's defuzzifier.
    ///
    /// ```text
    /// u = Σ_j ω^j A^j c̃^j / Σ_j ω^j A^j,     A^j c̃^j = A^j c^j − β^j a_LR^j · A^j L⁻¹(A^j)        (10), (16)
    /// ```
    ///
    /// The product `A L⁻¹(A)` is the [spread regressor](Shape::spread_regressor), finite as `A → 0`; rules with
    /// `A^j = 0` are left out. `strengths` (`m` long) receives the firing strengths.
    ///
    /// # Errors
    /// As [`Self::firing_strengths`]; [`Error::NoRuleFired`] if `Σ ω^j A^j = 0`; [`Error::NonFinite`] naming
    /// `defuzzified output u` if the result overflows.
    pub fn centre_average(&self, state: &[T], strengths: &mut [T]) -> Result<T> {
        self.firing_strengths(state, strengths)?;
        let mut numerator = T::zero();
        let mut denominator = T::zero();
        for (j, &a) in strengths.iter().enumerate() {
            let (Some(set), Some(&omega)) = (self.consequent(j), self.stage_two_credits.as_slice().get(j)) else {
                continue;
            };
            if a > T::zero() {
                let spread_term = set.credit * set.skew() * self.shape.spread_regressor(a);
                numerator += omega * (a * set.centre - spread_term);
                denominator += omega * a;
            }
        }
        output(numerator, denominator)
    }

    /// Rule `j`'s consequent parameters, if `j < m`.
    #[inline]
    pub(crate) fn consequent(&self, j: usize) -> Option<Consequent<T>> {
        Some(Consequent {
            centre: *self.centres.as_slice().get(j)?,
            left: *self.left_spreads.as_slice().get(j)?,
            right: *self.right_spreads.as_slice().get(j)?,
            credit: *self.stage_one_credits.as_slice().get(j)?,
        })
    }
}

/// One rule's consequent and stage-I credit, copied out for evaluation.
#[derive(Clone, Copy)]
pub(crate) struct Consequent<T> {
    centre: T,
    left: T,
    right: T,
    credit: T,
}

impl<T: Real> Consequent<T> {
    /// `B̃(u)`, (22) as decided in docs/design.md §2.
    #[inline]
    pub(crate) fn degree(&self, shape: Shape<T>, u: T) -> T {
        if u <= self.centre {
            shape.eval((self.centre - u) / (self.credit * self.left))
        } else {
            shape.eval((u - self.centre) / (self.credit * self.right))
        }
    }

    /// `a_LR = (a_L − a_R)/2`.
    #[inline]
    fn skew(&self) -> T {
        (self.left - self.right) * T::lit(0.5)
    }

    /// `c̃ = c − β a_LR L⁻¹(A)`, and `c` for `A = 0`, (16).
    #[inline]
    fn lmom_location(&self, shape: Shape<T>, degree: T) -> T {
        lmom_location(self.centre, self.credit * self.skew(), shape, degree)
    }
}

/// The LMOM location of a rule fired with the strength `degree`, (16) and (23): `c̃ = c − (β a_LR) L⁻¹(A)`, with
/// `skew = β a_LR`. A degree above 1 counts as 1 (`L⁻¹(1) = 0`); a rule that does not fire (`A ≤ 0`) is located
/// at its centre `c`. The controller's implication locations use it with `c = θc/ω_ii` and `β a_LR = θa/ω_ii`.
#[inline]
pub(crate) fn lmom_location<T: Real>(centre: T, skew: T, shape: Shape<T>, degree: T) -> T {
    let a = degree.min(T::one());
    if a <= T::zero() {
        return centre;
    }
    centre - skew * shape.inverse(a)
}

/// `numerator / denominator`, or [`Error::NoRuleFired`] for a zero denominator.
fn output<T: Real>(numerator: T, denominator: T) -> Result<T> {
    if denominator > T::zero() {
        finite("defuzzified output u", numerator / denominator)
    } else {
        Err(Error::NoRuleFired)
    }
}

fn check_centres<T: Real>(m: usize, centres: &[T]) -> Result<()> {
    same_size("consequent centres c", m, centres.len())?;
    centres
        .iter()
        .try_for_each(|&c| finite("consequent centres c", c).map(|_| ()))
}

fn check_spreads<T: Real>(name: &'static str, m: usize, spreads: &[T]) -> Result<()> {
    same_size(name, m, spreads.len())?;
    spreads.iter().try_for_each(|&a| positive(name, a).map(|_| ()))
}

fn check_stage_one<T: Real>(m: usize, credits: &[T]) -> Result<()> {
    check_spreads("stage-I credits beta", m, credits)
}

fn check_stage_two<T: Real>(m: usize, credits: &[T]) -> Result<()> {
    const NAME: &str = "stage-II credits omega";
    same_size(NAME, m, credits.len())?;
    credits.iter().try_for_each(|&omega| {
        finite(NAME, omega)?;
        if omega < T::zero() {
            Err(Error::OutOfRange {
                name: NAME,
                value: omega.to_f64(),
                min: 0.0,
                max: f64::INFINITY,
            })
        } else {
            Ok(())
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::membership::Membership;
    use nalgebra::{DVector, Dyn};
    use proptest::prelude::*;

    type System = FuzzySystem<f64, Dyn, Dyn, Dyn>;

    const RULES: usize = 6;

    /// Two inputs with 3 and 2 TYPE III labels: 6 rules, every one firing somewhere for every state.
    fn rule_base() -> GridRuleBase<f64, Dyn, Dyn, Dyn> {
        let shape = Shape::TypeIII { b: 2.0 };
        let x = [-1.0, 0.0, 1.0].map(|c| Membership::lr(c, 0.5, 0.5, shape).unwrap());
        let y = [-0.5, 0.5].map(|c| Membership::lr(c, 0.8, 0.4, shape).unwrap());
        GridRuleBase::new(&[0, 1], &[&x, &y]).unwrap()
    }

    #[derive(Clone, Debug)]
    struct Params {
        centres: Vec<f64>,
        left: Vec<f64>,
        right: Vec<f64>,
        beta: Vec<f64>,
        omega: Vec<f64>,
    }

    impl Params {
        fn system(&self, shape: Shape<f64>) -> System {
            let v = |values: &[f64]| DVector::from_column_slice(values);
            System::new(
                rule_base(),
                v(&self.centres),
                v(&self.left),
                v(&self.right),
                shape,
                v(&self.beta),
                v(&self.omega),
            )
            .unwrap()
        }
    }

    fn params() -> impl Strategy<Value = Params> {
        let rules = |range: core::ops::Range<f64>| proptest::collection::vec(range, RULES);
        (
            rules(-5.0..5.0),
            rules(0.2..2.0),
            rules(0.2..2.0),
            rules(0.5..2.0),
            rules(0.1..2.0),
        )
            .prop_map(|(centres, left, right, beta, omega)| Params {
                centres,
                left,
                right,
                beta,
                omega,
            })
    }

    fn shapes() -> impl Strategy<Value = Shape<f64>> {
        prop_oneof![
            (1.0..4.0).prop_map(|b| Shape::TypeI { b }),
            (1.0..4.0).prop_map(|b| Shape::TypeII { b }),
            (1.0..4.0).prop_map(|b| Shape::TypeIII { b }),
            Just(Shape::TypeIV {
                a3: 2.0,
                a2: -3.0,
                a1: 0.0
            }),
        ]
    }

    /// The aggregated set written out from its definition, independently of the implementation.
    fn reference_aggregate(system: &System, strengths: &[f64], u: f64) -> f64 {
        let shape = system.shape();
        (0..system.rules())
            .map(|j| {
                let (c, beta) = (system.centres()[j], system.stage_one_credits()[j]);
                let b = if u <= c {
                    shape.eval((c - u) / (beta * system.left_spreads()[j]))
                } else {
                    shape.eval((u - c) / (beta * system.right_spreads()[j]))
                };
                system.stage_two_credits()[j] * strengths[j].min(b)
            })
            .fold(0.0, f64::max)
    }

    /// `∫ g` over `[lo, hi]` by composite Simpson with `intervals` (even) intervals.
    fn simpson(g: impl Fn(f64) -> f64, lo: f64, hi: f64, intervals: usize) -> f64 {
        let h = (hi - lo) / intervals as f64;
        let inner: f64 = (1..intervals)
            .map(|i| {
                let weight = if i % 2 == 1 { 4.0 } else { 2.0 };
                weight * g(lo + h * i as f64)
            })
            .sum();
        (g(lo) + inner + g(hi)) * h / 3.0
    }

    #[test]
    fn reshaped_consequent_scales_both_spreads_by_the_stage_one_credit() {
        let shape = Shape::TypeII { b: 2.0 };
        let params = Params {
            centres: vec![1.0; RULES],
            left: vec![2.0; RULES],
            right: vec![0.5; RULES],
            beta: vec![0.25; RULES],
            omega: vec![1.0; RULES],
        };
        let system = params.system(shape);
        for x in [0.0, 0.3, 1.0, 2.5] {
            // β a_L = 0.5 on the left, β a_R = 0.125 on the right.
            let left = system.reshaped_consequent(0, 1.0 - 0.5 * x).unwrap();
            let right = system.reshaped_consequent(0, 1.0 + 0.125 * x).unwrap();
            assert!((left - shape.eval(x)).abs() < 1e-15, "left at {x}");
            assert!((right - shape.eval(x)).abs() < 1e-15, "right at {x}");
        }
        assert_eq!(system.reshaped_consequent(RULES, 0.0), None);
        assert_eq!(system.lmom_location(RULES, 0.5), None);
    }

    #[test]
    fn a_rule_that_does_not_fire_is_located_at_its_centre() {
        let params = Params {
            centres: vec![3.0; RULES],
            left: vec![2.0; RULES],
            right: vec![0.5; RULES],
            beta: vec![1.5; RULES],
            omega: vec![1.0; RULES],
        };
        for shape in [Shape::TypeI { b: 1.0 }, Shape::TypeIII { b: 2.0 }] {
            let system = params.system(shape);
            assert_eq!(system.lmom_location(0, 0.0), Some(3.0));
            assert_eq!(system.lmom_location(0, -1.0), Some(3.0));
            assert_eq!(system.lmom_location(0, 1.0), Some(3.0)); // L⁻¹(1) = 0
            // (23): TYPE III, b = 2: c − β a_LR sqrt(1/A − 1) with a_LR = 0.75.
            let expected = 3.0 - 1.5 * 0.75 * (1.0_f64 / 0.2 - 1.0).sqrt();
            if let Shape::TypeIII { .. } = shape {
                assert!((system.lmom_location(0, 0.2).unwrap() - expected).abs() < 1e-14);
            }
        }
    }

    proptest! {
        /// (16): the closed form equals the midpoint of the α-cut `{u : B̃(u) ≥ A}` found by scanning a grid of
        /// 200 001 points over ±25 β max(a_L, a_R) around the centre, to within one grid spacing.
        #[test]
        fn lmom_location_is_the_midpoint_of_the_alpha_cut(
            shape in shapes(),
            params in params(),
            rule in 0..RULES,
            degree in 0.05..0.95,
        ) {
            let system = params.system(shape);
            let (c, beta) = (params.centres[rule], params.beta[rule]);
            let half_width = 25.0 * beta * params.left[rule].max(params.right[rule]);
            let points = 200_001;
            let h = 2.0 * half_width / (points - 1) as f64;
            let mut cut = (f64::INFINITY, f64::NEG_INFINITY);
            for i in 0..points {
                let u = c - half_width + h * i as f64;
                if system.reshaped_consequent(rule, u).unwrap() >= degree {
                    cut = (cut.0.min(u), cut.1.max(u));
                }
            }
            prop_assert!(cut.0 > c - half_width && cut.1 < c + half_width, "cut {cut:?} not inside the grid");
            let midpoint = 0.5 * (cut.0 + cut.1);
            let location = system.lmom_location(rule, degree).unwrap();
            prop_assert!((location - midpoint).abs() <= h, "{location} vs {midpoint}, h = {h}");
        }

        /// With ω = 1 and a_L = a_R the centre average (10) is the zero-order Sugeno output Σ A c / Σ A (1e-12).
        #[test]
        fn centre_average_with_symmetric_sets_and_unit_omega_is_zero_order_sugeno(
            shape in shapes(),
            mut params in params(),
            state in proptest::array::uniform2(-1.5..1.5),
        ) {
            params.right = params.left.clone();
            params.omega = vec![1.0; RULES];
            let system = params.system(shape);
            let mut strengths = [0.0; RULES];
            let u = system.centre_average(&state, &mut strengths).unwrap();
            let total: f64 = strengths.iter().sum();
            let sugeno = strengths.iter().zip(&params.centres).map(|(a, c)| a * c).sum::<f64>() / total;
            prop_assert!((u - sugeno).abs() < 1e-12, "{u} vs {sugeno}");
        }

        /// (10) with the general credits is Σ ω A c̃ / Σ ω A over the LMOM locations (relative 1e-12).
        #[test]
        fn centre_average_weighs_the_lmom_locations_by_stage_two_credits(
            shape in shapes(),
            params in params(),
            state in proptest::array::uniform2(-1.5..1.5),
        ) {
            let system = params.system(shape);
            let mut strengths = [0.0; RULES];
            let u = system.centre_average(&state, &mut strengths).unwrap();
            let (mut numerator, mut denominator) = (0.0, 0.0);
            for (j, &a) in strengths.iter().enumerate() {
                numerator += params.omega[j] * a * system.lmom_location(j, a).unwrap();
                denominator += params.omega[j] * a;
            }
            let expected = numerator / denominator;
            prop_assert!((u - expected).abs() < 1e-12 * (1.0 + expected.abs()), "{u} vs {expected}");
        }

        /// (11): the mean of maxima is the LMOM location of the rule with the largest ω A (the centre of its
        /// plateau), to within the resolution h.
        #[test]
        fn max_criterion_is_the_lmom_location_of_the_strongest_rule(
            shape in shapes(),
            params in params(),
            state in proptest::array::uniform2(-1.5..1.5),
        ) {
            let system = params.system(shape);
            let grid = OutputGrid::new(-60.0, 60.0, 4001).unwrap();
            let mut strengths = [0.0; RULES];
            let u = system.max_criterion(&state, &mut strengths, &grid).unwrap();
            let weights: Vec<f64> = strengths.iter().zip(&params.omega).map(|(a, w)| a * w).collect();
            let strongest = (0..RULES).max_by(|&i, &j| weights[i].total_cmp(&weights[j])).unwrap();
            let runner_up = (0..RULES).filter(|&j| j != strongest).map(|j| weights[j]).fold(0.0, f64::max);
            prop_assume!(weights[strongest] > runner_up * (1.0 + 1e-9));
            // The mean of maxima is the α-cut's midpoint only while the cut lies on the grid: heavy-tailed
            // shapes (TYPE III, b = 1) fired weakly give cuts wider than the grid.
            let (c, beta, a) = (params.centres[strongest], params.beta[strongest], strengths[strongest]);
            let reach = beta * shape.inverse(a.min(1.0));
            prop_assume!(c - reach * params.left[strongest] > grid.lo() && c + reach * params.right[strongest] < grid.hi());
            let location = system.lmom_location(strongest, strengths[strongest]).unwrap();
            prop_assert!((u - location).abs() <= grid.resolution(), "{u} vs {location}");
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// (9): the trapezoid centre of area lies within the quadrature bound of the centroid found by Simpson on
        /// 16 times as many intervals. Each trapezoid cell errs by at most h times the oscillation of the
        /// integrand on it, and the centroid makes `g(u) = F(u) (u − u_COA)` integrate to zero, so
        /// `|u_h − u_COA| ≤ h V(g) / (A − h V(F))` with V the total variation and A the area, both measured on
        /// the fine grid. Also checks the result against the same trapezoid sum, and `aggregated_set` against
        /// the definition of F, both written out here.
        #[test]
        fn centre_of_area_matches_a_fine_simpson_integral(
            shape in shapes(),
            params in params(),
            state in proptest::array::uniform2(-1.5..1.5),
        ) {
            let system = params.system(shape);
            let grid = OutputGrid::new(-30.0, 30.0, 1201).unwrap();
            let mut strengths = [0.0; RULES];
            let u = system.centre_of_area(&state, &mut strengths, &grid).unwrap();
            let f = |u: f64| reference_aggregate(&system, &strengths, u);
            let intervals = 16 * (grid.points() - 1);
            let area = simpson(f, grid.lo(), grid.hi(), intervals);
            let reference = simpson(|u| f(u) * u, grid.lo(), grid.hi(), intervals) / area;
            let fine = |k: usize| grid.lo() + (grid.hi() - grid.lo()) * k as f64 / intervals as f64;
            let variation = |g: &dyn Fn(f64) -> f64| {
                (0..intervals).map(|k| (g(fine(k + 1)) - g(fine(k))).abs()).sum::<f64>()
            };
            let h = grid.resolution();
            let bound = h * variation(&|v| f(v) * (v - reference)) / (area - h * variation(&f));
            prop_assert!(bound > 0.0 && bound < 1.0, "bound {bound}");
            prop_assert!((u - reference).abs() <= bound, "{u} vs {reference}, bound {bound}");
            // The same trapezoid sum written out here: equal to rounding.
            let weight = |i: usize| if i == 0 || i + 1 == grid.points() { 0.5 } else { 1.0 };
            let (moment, mass) = (0..grid.points()).fold((0.0, 0.0), |(moment, mass), i| {
                let v = grid.point(i);
                (moment + weight(i) * f(v) * v, mass + weight(i) * f(v))
            });
            prop_assert!((u - moment / mass).abs() < 1e-12, "{u} vs {}", moment / mass);
            for k in 0..50 {
                let v = -30.0 + 1.2 * f64::from(k);
                prop_assert_eq!(system.aggregated_set(&strengths, v).unwrap(), f(v));
            }
        }
    }

    /// (9) on a set with a known centroid: a triangle consequent (c = 1, β a_L = 2, β a_R = 1) clipped at
    /// A = ½ is a trapezoid over [−1, 2] with the plateau [0, 1.5] and centroid 11/18. F is piecewise linear,
    /// so the trapezoid rule errs only in the four cells holding a kink, each by at most (slope jump) h²/8: the
    /// centroid is within h²/10 on grids not aligned with the kinks.
    #[test]
    fn centre_of_area_of_a_clipped_triangle_is_its_centroid() {
        let triangle = Shape::TypeI { b: 1.0 };
        let labels = [Membership::lr(0.0, 1.0, 1.0, triangle).unwrap()];
        let base = GridRuleBase::<f64, Dyn, Dyn, Dyn>::new(&[0], &[&labels]).unwrap();
        let v = |x: f64| DVector::from_element(1, x);
        let system = System::new(base, v(1.0), v(4.0), v(2.0), triangle, v(0.5), v(1.0)).unwrap();
        let mut strengths = [0.0];
        for points in [101, 301, 1001] {
            let grid = OutputGrid::new(-3.013, 3.007, points).unwrap();
            let u = system.centre_of_area(&[0.5], &mut strengths, &grid).unwrap();
            let h = grid.resolution();
            assert!((u - 11.0 / 18.0).abs() < 0.1 * h * h, "{points} points: {u}");
        }
        assert_eq!(strengths, [0.5]);
    }

    #[test]
    fn no_firing_rule_and_non_finite_input_are_errors() {
        let shape = Shape::TypeI { b: 1.0 };
        let labels = [Membership::lr(0.0, 1.0, 1.0, shape).unwrap()];
        let base = GridRuleBase::<f64, Dyn, Dyn, Dyn>::new(&[0], &[&labels]).unwrap();
        let one = DVector::from_element(1, 1.0);
        let system = System::with_unit_credits(base, one.clone(), one.clone(), one, shape).unwrap();
        let grid = OutputGrid::new(-2.0, 2.0, 11).unwrap();
        let mut strengths = [0.0];
        assert_eq!(system.centre_average(&[3.0], &mut strengths), Err(Error::NoRuleFired));
        assert_eq!(
            system.centre_of_area(&[3.0], &mut strengths, &grid),
            Err(Error::NoRuleFired)
        );
        assert_eq!(
            system.max_criterion(&[3.0], &mut strengths, &grid),
            Err(Error::NoRuleFired)
        );
        for bad in [f64::NAN, f64::INFINITY] {
            assert_eq!(
                system.centre_average(&[bad], &mut strengths),
                Err(Error::NonFinite("state"))
            );
            assert_eq!(
                system.max_criterion(&[bad], &mut strengths, &grid),
                Err(Error::NonFinite("state"))
            );
        }
        assert!(matches!(
            system.centre_average(&[0.0], &mut []),
            Err(Error::Dimension {
                name: "firing strengths",
                ..
            })
        ));
        // A zero stage-II credit silences the only rule.
        let mut silent = system.clone();
        silent.set_stage_two_credits(&[0.0]).unwrap();
        assert_eq!(silent.centre_average(&[0.5], &mut strengths), Err(Error::NoRuleFired));
        // The rule fires, but the grid misses the support [0, 2] of its consequent.
        let far = OutputGrid::new(5.0, 9.0, 11).unwrap();
        assert!(matches!(
            system.centre_of_area(&[0.5], &mut strengths, &far),
            Err(Error::Inconsistent(_))
        ));
        assert!(matches!(
            system.max_criterion(&[0.5], &mut strengths, &far),
            Err(Error::Inconsistent(_))
        ));
        // A = 0.5, TYPE I triangle: plateau [0.5, 1.5], centred at the LMOM location c = 1.
        let u = system.max_criterion(&[0.5], &mut strengths, &grid).unwrap();
        assert!((u - 1.0).abs() < 1e-12, "{u}");
    }

    #[test]
    fn invalid_parameters_are_rejected_by_name() {
        let good = Params {
            centres: vec![0.0; RULES],
            left: vec![1.0; RULES],
            right: vec![1.0; RULES],
            beta: vec![1.0; RULES],
            omega: vec![1.0; RULES],
        };
        let shape = Shape::TypeIII { b: 2.0 };
        let build = |edit: &dyn Fn(&mut Params)| {
            let mut p = good.clone();
            edit(&mut p);
            let v = |values: &[f64]| DVector::from_column_slice(values);
            System::new(
                rule_base(),
                v(&p.centres),
                v(&p.left),
                v(&p.right),
                shape,
                v(&p.beta),
                v(&p.omega),
            )
        };
        assert!(build(&|_| ()).is_ok());
        assert_eq!(
            build(&|p| p.centres[2] = f64::NAN),
            Err(Error::NonFinite("consequent centres c"))
        );
        assert_eq!(
            build(&|p| p.left[0] = 0.0),
            Err(Error::NonPositive("consequent left spreads a_L"))
        );
        assert_eq!(
            build(&|p| p.right[5] = -1.0),
            Err(Error::NonPositive("consequent right spreads a_R"))
        );
        assert_eq!(
            build(&|p| p.beta[1] = 0.0),
            Err(Error::NonPositive("stage-I credits beta"))
        );
        assert_eq!(
            build(&|p| p.beta[1] = f64::INFINITY),
            Err(Error::NonFinite("stage-I credits beta"))
        );
        assert_eq!(
            build(&|p| p.omega[3] = -0.5),
            Err(Error::OutOfRange {
                name: "stage-II credits omega",
                value: -0.5,
                min: 0.0,
                max: f64::INFINITY
            })
        );
        assert_eq!(
            build(&|p| p.omega[3] = f64::NAN),
            Err(Error::NonFinite("stage-II credits omega"))
        );
        assert_eq!(
            build(&|p| p.centres.push(1.0)),
            Err(Error::Dimension {
                name: "consequent centres c",
                expected: RULES,
                found: RULES + 1
            })
        );
        let v = DVector::from_element(RULES, 1.0);
        assert_eq!(
            System::with_unit_credits(rule_base(), v.clone(), v.clone(), v, Shape::TypeI { b: -1.0 }),
            Err(Error::NonPositive("shape b"))
        );

        // Setters validate everything before they change anything.
        let mut system = build(&|_| ()).unwrap();
        let before = system.clone();
        let mut beta = [2.0; RULES];
        beta[4] = -1.0;
        assert_eq!(
            system.set_stage_one_credits(&beta),
            Err(Error::NonPositive("stage-I credits beta"))
        );
        assert!(matches!(
            system.set_stage_two_credits(&[1.0; RULES - 1]),
            Err(Error::Dimension {
                name: "stage-II credits omega",
                ..
            })
        ));
        assert_eq!(
            system.set_centres(&[f64::NAN; RULES]),
            Err(Error::NonFinite("consequent centres c"))
        );
        assert_eq!(system, before);
        system.set_centres(&[4.0; RULES]).unwrap();
        system.set_stage_one_credits(&[0.5; RULES]).unwrap();
        system.set_stage_two_credits(&[0.0; RULES]).unwrap();
        assert_eq!(system.centres().as_slice(), &[4.0; RULES]);
        assert_eq!(system.stage_one_credits().as_slice(), &[0.5; RULES]);
        assert_eq!(system.stage_two_credits().as_slice(), &[0.0; RULES]);
        assert!(matches!(
            system.aggregated_set(&[0.0; 2], 0.0),
            Err(Error::Dimension { .. })
        ));
    }

    #[test]
    fn invalid_grids_are_rejected_by_name() {
        assert_eq!(
            OutputGrid::new(f64::NAN, 1.0, 3),
            Err(Error::NonFinite("output interval lo"))
        );
        assert_eq!(
            OutputGrid::new(0.0, f64::INFINITY, 3),
            Err(Error::NonFinite("output interval hi"))
        );
        assert!(matches!(OutputGrid::new(1.0, 1.0, 3), Err(Error::Inconsistent(_))));
        assert_eq!(
            OutputGrid::new(-f64::MAX, f64::MAX, 3),
            Err(Error::NonFinite("output interval width hi - lo"))
        );
        assert!(matches!(
            OutputGrid::new(0.0, 1.0, 1),
            Err(Error::OutOfRange {
                name: "grid points",
                ..
            })
        ));
        let grid = OutputGrid::new(-1.0, 3.0, 5).unwrap();
        assert_eq!(grid.resolution(), 1.0);
        assert_eq!(grid.point(4), 3.0);
    }
}
