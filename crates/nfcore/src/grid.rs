//! The sizes of a grid rule base, derived from its label counts, and evenly spaced labels.
//!
//! A grid rule base with `L_k` labels on input `k` has `K` inputs, `L = Σ L_k` labels in all and `M = Π L_k`
//! rules (5). The `const fn`s below compute them where a type needs them, so a fixed-size controller is named
//! by what a designer chooses (how many labels on each input) rather than by hand-multiplied totals:
//!
//! ```
//! use nfcore::grid;
//! use nfcore::nalgebra::Const;
//!
//! type Rules = Const<{ grid::rules(&[5, 5]) }>; // 25
//! type Labels = Const<{ grid::labels(&[5, 5]) }>; // 10
//! assert_eq!((grid::inputs(&[5, 5]), grid::labels(&[5, 5]), grid::rules(&[5, 5])), (2, 10, 25));
//! # let _: (Rules, Labels) = (Const, Const);
//! ```
//!
//! [`controller_type!`](crate::controller_type), [`design_type!`](crate::design_type) and
//! [`rule_base_type!`](crate::rule_base_type) spell whole types that way, with every size named, so that the
//! order and the input count cannot be swapped.

use crate::error::{Error, Result, finite, positive};
use crate::membership::{Membership, Shape};
use crate::real::Real;

/// The number of inputs `K` of a grid with `counts[k]` labels on input `k`.
pub const fn inputs(counts: &[usize]) -> usize {
    counts.len()
}

/// The number of labels `L = Σ L_k` of a grid with `counts[k]` labels on input `k` (saturating).
pub const fn labels(counts: &[usize]) -> usize {
    let mut total = 0usize;
    let mut k = 0;
    while k < counts.len() {
        total = total.saturating_add(counts[k]);
        k += 1;
    }
    total
}

/// The number of rules `M = Π L_k` of a grid with `counts[k]` labels on input `k` (5) (saturating).
pub const fn rules(counts: &[usize]) -> usize {
    let mut product = 1usize;
    let mut k = 0;
    while k < counts.len() {
        product = product.saturating_mul(counts[k]);
        k += 1;
    }
    product
}

/// The type of a fixed-size [`Controller`](crate::Controller), every size named and the derived ones computed.
///
/// `controller_type!(f32, subsystems = 1, order = 2, labels = [5, 5])` is
/// `Controller<f32, Const<1>, Const<2>, Const<2>, Const<10>, Const<25>>`: one subsystem of order 2 whose rule
/// base has two inputs with five labels each, so 10 labels and 25 rules.
///
/// ```
/// type Tracker = nfcore::controller_type!(f32, subsystems = 1, order = 2, labels = [5, 5]);
/// # fn sizes(c: &Tracker) -> (usize, usize, usize) { (c.design().subsystems(), c.design().order(), c.design().rules()) }
/// ```
#[macro_export]
macro_rules! controller_type {
    ($t:ty, subsystems = $n:expr, order = $p:expr, labels = [$($l:expr),+ $(,)?] $(,)?) => {
        $crate::__grid_sized!(Controller, $t, $n, $p, [$($l),+])
    };
}

/// The type of a fixed-size [`Design`](crate::Design), as [`controller_type!`](crate::controller_type).
///
/// ```
/// type TrackerDesign = nfcore::design_type!(f32, subsystems = 1, order = 2, labels = [5, 5]);
/// ```
#[macro_export]
macro_rules! design_type {
    ($t:ty, subsystems = $n:expr, order = $p:expr, labels = [$($l:expr),+ $(,)?] $(,)?) => {
        $crate::__grid_sized!(Design, $t, $n, $p, [$($l),+])
    };
}

/// `$name<T, Const<N>, Const<P>, K, L, M>` with K, L and M derived from the label counts; behind
/// [`controller_type!`](crate::controller_type) and [`design_type!`](crate::design_type).
#[doc(hidden)]
#[macro_export]
macro_rules! __grid_sized {
    ($name:ident, $t:ty, $n:expr, $p:expr, [$($l:expr),+]) => {
        $crate::$name<
            $t,
            $crate::nalgebra::Const<{ $n }>,
            $crate::nalgebra::Const<{ $p }>,
            $crate::nalgebra::Const<{ $crate::grid::inputs(&[$($l),+]) }>,
            $crate::nalgebra::Const<{ $crate::grid::labels(&[$($l),+]) }>,
            $crate::nalgebra::Const<{ $crate::grid::rules(&[$($l),+]) }>,
        >
    };
}

/// The type of a fixed-size [`GridRuleBase`](crate::GridRuleBase) with `labels[k]` labels on input `k`.
///
/// ```
/// type Grid = nfcore::rule_base_type!(f32, labels = [5, 5]); // GridRuleBase<f32, Const<2>, Const<10>, Const<25>>
/// ```
#[macro_export]
macro_rules! rule_base_type {
    ($t:ty, labels = [$($l:expr),+ $(,)?] $(,)?) => {
        $crate::GridRuleBase<
            $t,
            $crate::nalgebra::Const<{ $crate::grid::inputs(&[$($l),+]) }>,
            $crate::nalgebra::Const<{ $crate::grid::labels(&[$($l),+]) }>,
            $crate::nalgebra::Const<{ $crate::grid::rules(&[$($l),+]) }>,
        >
    };
}

impl<T: Real> Membership<T> {
    /// `COUNT` LR labels of one shape with centres evenly spaced from `lo` to `hi` (both included, the centres
    /// `lo + k h` as `numpy.linspace` computes them) and both spreads equal to the spacing `h`, so each label
    /// falls to `L(1)` at its neighbours' centres.
    ///
    /// With a shape for which `L(x) + L(1 − x) = 1` on `[0, 1]` and `L = 0` beyond, the triangle
    /// (`Shape::TypeI { b: 1 }`) or the smoothstep (`Shape::TypeIV { a3: 2, a2: −3, a1: 0 }`), at most two
    /// neighbours overlap and their degrees add up to 1 everywhere on `[lo, hi]`: the partition of unity of
    /// Fact 1. The other shapes give a grid without that property (a TYPE III label never reaches 0).
    ///
    /// ```
    /// use nfcore::{Membership, Shape};
    ///
    /// let labels: [Membership<f64>; 5] = Membership::evenly_spaced(-0.8, 0.8, Shape::TypeI { b: 1.0 })?;
    /// let total: f64 = labels.iter().map(|label| label.degree(0.3)).sum();
    /// assert!((total - 1.0).abs() < 1e-15);
    /// # Ok::<(), nfcore::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::OutOfRange`] naming `count` for fewer than 2 labels, [`Error::NonFinite`] naming `lo` or `hi`,
    /// [`Error::Inconsistent`] unless `lo < hi`, [`Error::NonFinite`] or [`Error::NonPositive`] naming the spacing
    /// when it overflows or rounds to 0,
    /// and the errors of [`Shape::validate`].
    pub fn evenly_spaced<const COUNT: usize>(lo: T, hi: T, shape: Shape<T>) -> Result<[Self; COUNT]> {
        if COUNT < 2 {
            return Err(Error::OutOfRange {
                name: "count (labels of evenly_spaced)",
                value: COUNT as f64,
                min: 2.0,
                max: usize::MAX as f64,
            });
        }
        finite("lo", lo)?;
        finite("hi", hi)?;
        if lo >= hi {
            return Err(Error::Inconsistent("evenly spaced labels need lo < hi"));
        }
        let spacing = positive(
            "spacing (hi - lo) / (count - 1)",
            (hi - lo) / T::lit((COUNT - 1) as f64),
        )?;
        shape.validate()?;
        // Every label is valid once the spacing is positive and finite; the first error (none) is kept all the
        // same, so that no path needs a panic.
        let mut failure = None;
        let labels = core::array::from_fn(|k| {
            let centre = if k + 1 == COUNT {
                hi
            } else {
                T::lit(k as f64) * spacing + lo
            };
            Membership::lr(centre, spacing, spacing, shape).unwrap_or_else(|error| {
                failure.get_or_insert(error);
                Membership::Gaussian {
                    centre,
                    width: T::one(),
                }
            })
        });
        match failure {
            Some(error) => Err(error),
            None => Ok(labels),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRIANGLE: Shape<f64> = Shape::TypeI { b: 1.0 };
    const SMOOTHSTEP: Shape<f64> = Shape::TypeIV {
        a3: 2.0,
        a2: -3.0,
        a1: 0.0,
    };

    fn total<const COUNT: usize>(labels: &[Membership<f64>; COUNT], s: f64) -> f64 {
        labels.iter().map(|label| label.degree(s)).sum()
    }

    #[test]
    fn derived_sizes_are_the_sum_and_the_product() {
        assert_eq!((inputs(&[3, 4, 5]), labels(&[3, 4, 5]), rules(&[3, 4, 5])), (3, 12, 60));
        assert_eq!((labels(&[]), rules(&[])), (0, 1));
        assert_eq!(rules(&[usize::MAX, 2]), usize::MAX);
    }

    #[test]
    fn triangles_and_smoothsteps_partition_unity_on_the_range() {
        for shape in [TRIANGLE, SMOOTHSTEP] {
            let labels: [Membership<f64>; 7] = Membership::evenly_spaced(-1.5, 2.0, shape).unwrap();
            for k in 0..=700 {
                let s = -1.5 + 3.5 * f64::from(k) / 700.0;
                assert!(
                    (total(&labels, s) - 1.0).abs() < 1e-12,
                    "{shape:?} at {s}: {}",
                    total(&labels, s)
                );
                // At most two neighbours fire (the induction of Fact 1 rests on it).
                assert!(labels.iter().filter(|label| label.degree(s) > 0.0).count() <= 2);
            }
        }
    }

    #[test]
    fn centres_are_numpy_linspace_and_spreads_the_spacing() {
        let labels: [Membership<f64>; 5] = Membership::evenly_spaced(-0.8, 0.8, Shape::TypeIII { b: 2.0 }).unwrap();
        // numpy.linspace(-0.8, 0.8, 5): k * 0.4 - 0.8, the last set to 0.8 exactly.
        let expected = [-0.8, -0.4, 0.0, 3.0 * 0.4 - 0.8, 0.8];
        for (label, centre) in labels.iter().zip(expected) {
            let Membership::Lr(set) = label else {
                panic!("an LR label")
            };
            assert_eq!((set.centre(), set.left(), set.right()), (centre, 0.4, 0.4));
        }
        // TYPE III never reaches 0: the grid is not a partition of unity (the degrees add up to more than 1).
        assert!(total(&labels, 0.0) > 1.1);
    }

    #[test]
    fn bad_ranges_name_the_argument() {
        let shape = TRIANGLE;
        assert!(matches!(
            Membership::<f64>::evenly_spaced::<1>(0.0, 1.0, shape),
            Err(Error::OutOfRange {
                name: "count (labels of evenly_spaced)",
                ..
            })
        ));
        assert_eq!(
            Membership::evenly_spaced::<3>(f64::NAN, 1.0, shape),
            Err(Error::NonFinite("lo"))
        );
        assert_eq!(
            Membership::evenly_spaced::<3>(0.0, f64::INFINITY, shape),
            Err(Error::NonFinite("hi"))
        );
        assert!(matches!(
            Membership::evenly_spaced::<3>(1.0, 1.0, shape),
            Err(Error::Inconsistent(_))
        ));
        assert_eq!(
            Membership::evenly_spaced::<3>(-f64::MAX, f64::MAX, shape),
            Err(Error::NonFinite("spacing (hi - lo) / (count - 1)"))
        );
        assert_eq!(
            Membership::evenly_spaced::<3>(0.0, 1.0, Shape::TypeIII { b: 0.0 }),
            Err(Error::NonPositive("shape b"))
        );
    }
}
