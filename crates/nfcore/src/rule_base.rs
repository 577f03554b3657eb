//! Grid rule bases: every combination of one label per input is a rule (5), matched with the product T-norm (A4)
//! after a singleton fuzzifier (A2).
//!
//! ```text
//! A^j(s) = Π_k A_k^{l_k(j)}(s_k),     j = l_1 + L_1 (l_2 + L_2 (l_3 + …)),     m = Π_k L_k
//! ```
//!
//! The first input's label varies fastest. The m firing strengths are built as an incremental tensor product,
//! input by input, so each label's degree is evaluated once and the whole grid costs about `m · L/(L − 1)`
//! multiplications instead of `m · K`.

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector, U1};

use crate::dims::dim;
use crate::error::{Error, Result, same_size};
#[cfg(feature = "std")]
use crate::exp::{LANES, Labels, label_degrees, mask, select};
use crate::limits::MAX_RULES;
use crate::membership::Membership;
#[cfg(feature = "std")]
use crate::membership::{LrLanes, Shape, lr_degrees};
use crate::real::Real;

/// A grid rule base over `K` inputs with `L` labels in all and `M = Π L_k` rules.
///
/// `K`, `L` and `M` are nalgebra dimensions: `Const<_>` for firmware (no heap), `Dyn` with the `alloc` feature.
#[derive(Clone, PartialEq)]
pub struct GridRuleBase<T, K, L, M>
where
    T: Real,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: Allocator<K> + Allocator<L>,
{
    /// Index into the state slice of each input.
    inputs: OVector<usize, K>,
    /// Number of labels `L_k` of each input.
    counts: OVector<usize, K>,
    /// All labels, the first input's first.
    labels: OVector<Membership<T>, L>,
    /// The number of rules `m`.
    rules: M,
    /// The labels' constants lane by lane, when their degrees can be evaluated together (`std` builds: on
    /// `no_std` targets a rule base holds its labels only). Derived from `labels`, so it compares equal whenever
    /// they do.
    #[cfg(feature = "std")]
    lanes: Option<Lanes>,
}

/// The fields that define the rule base; the lanes are derived from them.
impl<T, K, L, M> core::fmt::Debug for GridRuleBase<T, K, L, M>
where
    T: Real,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: Allocator<K> + Allocator<L>,
{
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("GridRuleBase")
            .field("inputs", &self.inputs)
            .field("counts", &self.counts)
            .field("labels", &self.labels)
            .field("rules", &self.rules)
            .finish()
    }
}

impl<T, K, L, M> GridRuleBase<T, K, L, M>
where
    T: Real,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: Allocator<K> + Allocator<L>,
{
    /// A rule base whose input `k` reads `state[inputs[k]]` and is covered by the labels `labels[k]`.
    ///
    /// # Errors
    /// [`Error::Dimension`] when a size disagrees with the type's fixed dimensions (`K` inputs, `L` labels in all,
    /// `M` rules) or when `inputs` and `labels` differ in length; [`Error::NonPositive`] for an input without
    /// labels; [`Error::OutOfRange`] for more than [`MAX_RULES`] rules; the membership functions' own validation
    /// errors.
    pub fn new(inputs: &[usize], labels: &[&[Membership<T>]]) -> Result<Self> {
        same_size("labels (one list per input)", inputs.len(), labels.len())?;
        if inputs.is_empty() {
            return Err(Error::NonPositive("number of inputs"));
        }
        let mut rules: usize = 1;
        let mut total = 0;
        for set in labels {
            if set.is_empty() {
                return Err(Error::NonPositive("number of labels of an input"));
            }
            for label in set.iter() {
                label.validate()?;
            }
            // Checked before anything is allocated: 40 inputs with 2 labels each are 2⁴⁰ rules.
            rules = rules
                .checked_mul(set.len())
                .filter(|&r| r <= MAX_RULES)
                .ok_or(Error::OutOfRange {
                    name: "number of rules (the product of the label counts)",
                    value: labels.iter().map(|set| set.len() as f64).product(),
                    min: 1.0,
                    max: MAX_RULES as f64,
                })?;
            total += set.len();
        }
        let k: K = dim("inputs", inputs.len())?;
        let l: L = dim("labels (all inputs)", total)?;
        let m: M = dim("rules", rules)?;
        Ok(Self {
            inputs: OVector::from_iterator_generic(k, U1, inputs.iter().copied()),
            counts: OVector::from_iterator_generic(k, U1, labels.iter().map(|set| set.len())),
            labels: OVector::from_iterator_generic(l, U1, labels.iter().flat_map(|set| set.iter().copied())),
            rules: m,
            #[cfg(feature = "std")]
            lanes: Lanes::new(labels),
        })
    }

    /// The number of rules `m`.
    pub fn rules(&self) -> usize {
        self.rules.value()
    }

    /// The dimension value of the rule count (for allocating matching storage).
    pub fn rules_dim(&self) -> M {
        self.rules
    }

    /// The number of inputs `K`.
    pub fn inputs(&self) -> usize {
        self.inputs.len()
    }

    /// The state index that input `k` reads, if `k < K`.
    pub fn input_index(&self, k: usize) -> Option<usize> {
        self.inputs.get(k).copied()
    }

    /// The smallest state length this rule base can read.
    pub fn min_state_len(&self) -> usize {
        self.inputs.iter().max().map_or(0, |&i| i + 1)
    }

    /// The number of labels `L_k` of input `k`, if `k < K`.
    pub fn label_count(&self, k: usize) -> Option<usize> {
        self.counts.get(k).copied()
    }

    /// The labels of input `k`, if `k < K`.
    pub fn labels(&self, k: usize) -> Option<&[Membership<T>]> {
        let start: usize = self.counts.iter().take(k).sum();
        let count = self.label_count(k)?;
        self.labels.as_slice().get(start..start + count)
    }

    /// The label of every input in rule `rule`, written to `labels` (length `K`); `None` if `rule ≥ m` or
    /// `labels` has the wrong length.
    pub fn rule_labels(&self, rule: usize, labels: &mut [usize]) -> Option<()> {
        if rule >= self.rules() || labels.len() != self.inputs() {
            return None;
        }
        let mut rest = rule;
        for (label, &count) in labels.iter_mut().zip(self.counts.iter()) {
            *label = rest % count;
            rest /= count;
        }
        Some(())
    }

    /// The rule whose input `k` has label `labels[k]`; `None` for a label out of range or a wrong length.
    pub fn rule_index(&self, labels: &[usize]) -> Option<usize> {
        if labels.len() != self.inputs() {
            return None;
        }
        let mut index = 0;
        let mut stride = 1;
        for (&label, &count) in labels.iter().zip(self.counts.iter()) {
            if label >= count {
                return None;
            }
            index += label * stride;
            stride *= count;
        }
        Some(index)
    }

    /// The firing strengths `A^j(s)` of all `m` rules for the state `state`, written to `strengths`.
    ///
    /// No allocation; cost about `m · L/(L − 1)` multiplications plus one membership evaluation per label.
    ///
    /// # Errors
    /// [`Error::Dimension`] if `state` is shorter than [`Self::min_state_len`] or `strengths` is not `m` long.
    pub fn firing_strengths(&self, state: &[T], strengths: &mut [T]) -> Result<()> {
        same_size("firing strengths", self.rules(), strengths.len())?;
        if state.len() < self.min_state_len() {
            return Err(Error::Dimension {
                name: "state",
                expected: self.min_state_len(),
                found: state.len(),
            });
        }
        self.tensor_product(state, strengths);
        Ok(())
    }

    /// The incremental tensor product behind [`Self::firing_strengths`], for sizes already checked.
    ///
    /// After input `k`, the first `Π_{i≤k} L_i` entries hold the partial products; label `l > 0` of input `k`
    /// writes block `l` from block 0, then block 0 is scaled by label 0, so block 0 is read before it changes.
    #[cfg_attr(feature = "std", inline(always))] // Into the dispatched step (see `controller::measured_step`).
    #[cfg_attr(not(feature = "std"), inline)]
    pub(crate) fn tensor_product(&self, state: &[T], strengths: &mut [T]) {
        let Some(first) = strengths.first_mut() else {
            return;
        };
        // Every label's degree first, together where `degrees` can (their exponentials in one call).
        if let Some(degrees) = self.degrees(state) {
            product_of_degrees(&degrees, self.counts.as_slice(), strengths);
            return;
        }
        *first = T::one();
        let mut len = 1;
        let mut labels = self.labels.as_slice();
        // Over slices: nalgebra's iterators over the two K-vectors cost some 40 instructions an input.
        for (&input, &count) in self.inputs.as_slice().iter().zip(self.counts.as_slice()) {
            let s = state.get(input).copied().unwrap_or_else(T::zero);
            let Some((own, rest)) = labels.split_at_checked(count) else {
                return;
            };
            labels = rest;
            let Some(grid) = strengths.get_mut(..len * count) else {
                return;
            };
            // Label by label as the blocks take them.
            if len == 1 {
                let partial = grid.first().copied().unwrap_or_else(T::one);
                for (out, label) in grid.iter_mut().zip(own) {
                    *out = partial * label.degree(s);
                }
            } else if let Some((head, tail)) = grid.split_at_mut_checked(len) {
                for (block, label) in tail.chunks_exact_mut(len.max(1)).zip(own.iter().skip(1)) {
                    scale(block, head, label.degree(s));
                }
                if let Some(label) = own.first() {
                    scale_in_place(head, label.degree(s));
                }
            }
            len *= count;
        }
    }

    /// The degrees of every label at `state`, when the rule base has [`Lanes`] (`std` builds): evaluated together,
    /// in vector registers where the CPU has them, with the bits of [`Membership::degree`]; `None` otherwise, and
    /// the caller takes [`Membership::degree`] label by label. Label by label, the first input's first.
    #[inline(always)]
    fn degrees(&self, state: &[T]) -> Option<[T; 16]> {
        #[cfg(feature = "std")]
        {
            let lanes = self.lanes.as_ref()?;
            // Each input's value into its labels' lanes, which follow one another: every lane from the input's
            // first on, the later inputs over the earlier ones, by a select of bits with a mask from the lane's
            // index. That compiles to whole-register blends and stores; `if k >= first` became a jump into a run
            // of one-lane stores, and the kernel's vector loads of the lanes, unable to take their values from
            // several pending stores, waited for them to reach the cache.
            let mut s = [0.0; LANES];
            let mut first = 0;
            for (&input, &count) in self.inputs.as_slice().iter().zip(self.counts.as_slice()) {
                let value = state.get(input).copied().unwrap_or_else(T::zero).to_f64();
                for (k, lane) in s.iter_mut().enumerate() {
                    *lane = select(mask(k >= first), value, *lane);
                }
                first += count;
            }
            Some(
                match lanes {
                    Lanes::Exponential(labels) => label_degrees(labels, &s),
                    Lanes::Lr(labels) => lr_degrees(labels, &s),
                }
                .map(T::lit),
            )
        }
        #[cfg(not(feature = "std"))]
        {
            let _ = state;
            None
        }
    }
}

/// [`GridRuleBase::tensor_product`] from every label's degree, `degrees` (label by label, the first input's first;
/// `counts` the labels of each input): the first two inputs as one outer product `A^(i + L_1 j) = d_1i · d_2j` (the
/// partial product `1 · d_1i` is `d_1i` exactly), each further input by [`input_product`].
#[inline(always)]
fn product_of_degrees<T: Real>(degrees: &[T], counts: &[usize], strengths: &mut [T]) {
    let Some((&first, counts)) = counts.split_first() else {
        return;
    };
    let Some((own, mut degrees)) = degrees.split_at_checked(first) else {
        return;
    };
    let Some((&second, counts)) = counts.split_first() else {
        strengths.iter_mut().zip(own).for_each(|(out, &degree)| *out = degree);
        return;
    };
    let Some((next, rest)) = degrees.split_at_checked(second) else {
        return;
    };
    degrees = rest;
    // The robot's four labels and the paper's five with their count known to the compiler, which unrolls the
    // blocks.
    if let Ok(own) = <&[T; 4]>::try_from(own) {
        outer_product(strengths, own, next);
    } else if let Ok(own) = <&[T; 5]>::try_from(own) {
        outer_product(strengths, own, next);
    } else {
        outer_product(strengths, own, next);
    }
    let mut len = first * second;
    for &count in counts {
        let (Some((own, rest)), Some(grid)) = (degrees.split_at_checked(count), strengths.get_mut(..len * count))
        else {
            return;
        };
        degrees = rest;
        input_product(grid, len, own);
        len *= count;
    }
}

/// `out_(i + L_1 j) = first_i · second_j` for the first two inputs' degrees.
#[inline(always)]
fn outer_product<T: Real>(out: &mut [T], first: &[T], second: &[T]) {
    // `first` is never empty (every input has a label, by construction); `max` lets the compiler see it too.
    for (block, &d2) in out.chunks_exact_mut(first.len().max(1)).zip(second) {
        for (out, &d1) in block.iter_mut().zip(first) {
            *out = d1 * d2;
        }
    }
}

/// One input's step of the tensor product: `grid` (`len · L_k` entries, the first `len` the partial products so
/// far) filled with the products by the degrees of its labels, `degrees`; from [`WIDE`] entries in one dispatched
/// call for all its blocks.
#[inline(always)]
fn input_product<T: Real>(grid: &mut [T], len: usize, degrees: &[T]) {
    if cfg!(feature = "std") && grid.len() >= WIDE {
        input_product_dispatched(grid, len, degrees);
    } else {
        input_product_inline(grid, len, degrees);
    }
}

#[inline(always)]
fn input_product_inline<T: Real>(grid: &mut [T], len: usize, degrees: &[T]) {
    let (Some((head, tail)), Some((&first, rest))) = (grid.split_at_mut_checked(len), degrees.split_first()) else {
        return;
    };
    // `len ≥ 1` always (every input has a label, by construction); `max` lets the compiler see it too.
    for (block, &degree) in tail.chunks_exact_mut(len.max(1)).zip(rest) {
        scale_inline(block, head, degree);
    }
    scale_in_place_inline(head, first);
}

/// [`input_product_inline`], compiled for the CPU found at run time.
#[cfg_attr(
    feature = "std",
    multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx512f+avx512vl"))
)]
#[cfg_attr(feature = "std", inline(always))] // The dispatcher, into the step's copy (see `controller::measured_step`).
fn input_product_dispatched<T: Real>(grid: &mut [T], len: usize, degrees: &[T]) {
    input_product_inline(grid, len, degrees);
}

/// The constants of a rule base's labels lane by lane, for [`GridRuleBase::degrees`]: built once with the rule
/// base, so that a step only writes each lane's input value (the labels' order: input by input). The labels' kind
/// decides how the lanes are evaluated.
#[cfg(feature = "std")]
#[derive(Clone, Debug, PartialEq)]
enum Lanes {
    /// Exponential shapes (Gaussian, sigmoid) in `f64`: [`label_degrees`], whose exponentials are glibc's `exp`.
    Exponential(Labels),
    /// LR sets of TYPE III with `b = 2`, the paper's (23), in `f64`: [`lr_degrees`].
    Lr(LrLanes),
}

#[cfg(feature = "std")]
impl Lanes {
    /// The lanes of the labels of every input (`labels[k]` for input `k`), when the scalar is `f64` and there are
    /// at most [`LANES`] labels, all exponential or all LR of TYPE III with `b = 2`; `None` otherwise. Unused lanes
    /// repeat the first label (an argument in the exponential's fast range when its is).
    fn new<T: Real>(labels: &[&[Membership<T>]]) -> Option<Self> {
        if core::any::TypeId::of::<T>() != core::any::TypeId::of::<f64>() {
            return None;
        }
        let mut all = labels.iter().flat_map(|set| set.iter());
        let mut slots = [all.next()?; LANES];
        for (count, label) in all.enumerate() {
            *slots.get_mut(count + 1)? = label;
        }
        let lr = |label: &Membership<T>| match label {
            Membership::Lr(set) => matches!(set.shape(), Shape::TypeIII { b } if b == T::lit(2.0)).then_some(*set),
            _ => None,
        };
        let lanes = if slots.iter().all(|&label| lr(label).is_some()) {
            let mut constants = LrLanes {
                centre: [0.0; LANES],
                left2: [1.0; LANES],
                right2: [1.0; LANES],
            };
            let square = |spread: T| spread.to_f64() * spread.to_f64();
            for (j, &label) in slots.iter().enumerate() {
                let set = lr(label)?;
                constants.centre[j] = set.centre().to_f64();
                constants.left2[j] = square(set.left());
                constants.right2[j] = square(set.right());
            }
            Self::Lr(constants)
        } else {
            let mut constants = Labels {
                centre: [0.0; LANES],
                divisor: [1.0; LANES],
                slope: [0.0; LANES],
                gaussian: [false; LANES],
            };
            for (j, &label) in slots.iter().enumerate() {
                let (centre, divisor, slope, gaussian) = match *label {
                    Membership::Gaussian { centre, width } => (centre, width, T::one(), true),
                    Membership::SigmoidFalling { centre, slope } => (centre, T::one(), slope, false),
                    Membership::SigmoidRising { centre, slope } => (centre, T::one(), -slope, false),
                    Membership::Lr(_) => return None,
                };
                constants.centre[j] = centre.to_f64();
                constants.divisor[j] = divisor.to_f64();
                constants.slope[j] = slope.to_f64();
                constants.gaussian[j] = gaussian;
            }
            Self::Exponential(constants)
        };
        Some(lanes)
    }
}

/// The block length (or, from the degrees together, the input's grid length) from which the tensor product's
/// products take the copies compiled for the CPU found at run time (AVX2, AVX-512; `std` builds only): shorter ones
/// stay inline, where a dispatched call would cost more than it saves. The copies multiply the same numbers: the
/// same bits.
const WIDE: usize = 64;

/// `out_k = partial_k · degree`: one block of the tensor product.
#[inline(always)]
fn scale<T: Real>(out: &mut [T], partial: &[T], degree: T) {
    if cfg!(feature = "std") && out.len() >= WIDE {
        scale_dispatched(out, partial, degree);
    } else {
        scale_inline(out, partial, degree);
    }
}

/// `values_k ← values_k · degree`: block 0 of the tensor product, after the others are written from it.
#[inline(always)]
fn scale_in_place<T: Real>(values: &mut [T], degree: T) {
    if cfg!(feature = "std") && values.len() >= WIDE {
        scale_in_place_dispatched(values, degree);
    } else {
        scale_in_place_inline(values, degree);
    }
}

#[inline(always)]
fn scale_inline<T: Real>(out: &mut [T], partial: &[T], degree: T) {
    for (out, &partial) in out.iter_mut().zip(partial) {
        *out = partial * degree;
    }
}

#[inline(always)]
fn scale_in_place_inline<T: Real>(values: &mut [T], degree: T) {
    for value in values.iter_mut() {
        *value *= degree;
    }
}

/// [`scale_inline`], compiled for the CPU found at run time.
#[cfg_attr(
    feature = "std",
    multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx512f+avx512vl"))
)]
#[cfg_attr(feature = "std", inline(always))] // The dispatcher, into the step's copy (see `controller::measured_step`).
fn scale_dispatched<T: Real>(out: &mut [T], partial: &[T], degree: T) {
    scale_inline(out, partial, degree);
}

/// [`scale_in_place_inline`], compiled for the CPU found at run time.
#[cfg_attr(
    feature = "std",
    multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx512f+avx512vl"))
)]
#[cfg_attr(feature = "std", inline(always))] // The dispatcher, into the step's copy (see `controller::measured_step`).
fn scale_in_place_dispatched<T: Real>(values: &mut [T], degree: T) {
    scale_in_place_inline(values, degree);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::membership::Shape;
    use nalgebra::{Const, Dyn};

    fn triangle(c: f64) -> Membership<f64> {
        Membership::lr(c, 1.0, 1.0, Shape::TypeI { b: 1.0 }).unwrap()
    }

    /// The degrees evaluated together of one input's labels at `s`, if they take that path.
    fn together<T: Real>(labels: &[Membership<T>], s: T) -> Option<[T; 16]> {
        GridRuleBase::<T, Dyn, Dyn, Dyn>::new(&[0], &[labels])
            .unwrap()
            .degrees(&[s])
    }

    #[test]
    fn exponential_labels_together_give_the_degrees_one_by_one() {
        // The robot's four labels (and mixed orders, fewer labels, steep slopes, narrow widths) over inputs from
        // far left to far right: the degrees evaluated together against `Membership::degree`, bit for bit where
        // `f64::exp` is glibc's on a CPU with FMA (the algorithm `degrees` copies), else within 2 ulp.
        let sets = [
            vec![
                Membership::sigmoid_falling(-1.0, 5.0).unwrap(),
                Membership::gaussian(-0.6, 1.0).unwrap(),
                Membership::gaussian(0.6, 1.0).unwrap(),
                Membership::sigmoid_rising(1.0, 5.0).unwrap(),
            ],
            vec![
                Membership::gaussian(0.3, 0.01).unwrap(),
                Membership::sigmoid_rising(-2.0, 300.0).unwrap(),
                Membership::sigmoid_falling(0.5, 0.2).unwrap(),
            ],
            vec![
                Membership::gaussian(0.0, 2.0).unwrap(),
                Membership::sigmoid_rising(0.0, 1.0).unwrap(),
            ],
        ];
        let glibc = cfg!(all(target_arch = "x86_64", target_os = "linux", target_env = "gnu"))
            && std::arch::is_x86_feature_detected!("fma");
        let mut inputs: Vec<f64> = (-4000..=4000).map(|k| f64::from(k) * 1e-3).collect();
        inputs.extend([-1e6, -40.0, -1e-20, 0.0, 1e-20, 40.0, 1e6, 0.6, -1.0]);
        for labels in &sets {
            for &s in &inputs {
                let degrees = together(labels, s).unwrap();
                for (label, &found) in labels.iter().zip(&degrees) {
                    let expected = label.degree(s);
                    if glibc {
                        assert_eq!(found.to_bits(), expected.to_bits(), "{label:?} at {s}");
                    } else {
                        assert!(
                            (found - expected).abs() <= 4.0 * f64::EPSILON * expected,
                            "{label:?} at {s}"
                        );
                    }
                }
            }
        }
        // Not for LR labels, more than sixteen, or `f32`.
        let mixed = [Membership::gaussian(0.0, 1.0).unwrap(), triangle(0.0)];
        assert!(together(&mixed, 0.5).is_none());
        assert!(together(&[Membership::gaussian(0.0, 1.0).unwrap(); 17], 0.5).is_none());
        assert!(together(&[Membership::gaussian(0.0_f32, 1.0).unwrap(); 2], 0.5).is_none());
    }

    #[test]
    fn lr_labels_together_give_the_bits_of_the_degrees_one_by_one() {
        // TYPE III, b = 2 (the paper's labels (23)) with unequal spreads, over inputs on both
        // sides of every centre, at the centres, the exact zeros, ±∞ (the limits, 0) and NaN (NaN).
        fn check(labels: &[Membership<f64>], inputs: &[f64]) {
            for &s in inputs {
                let degrees = together(labels, s).unwrap();
                for (label, &found) in labels.iter().zip(&degrees) {
                    let expected = label.degree(s);
                    let same = found.to_bits() == expected.to_bits();
                    assert!(same || (found.is_nan() && expected.is_nan()), "{label:?} at {s}");
                }
            }
        }
        let shape = Shape::TypeIII { b: 2.0 };
        let labels: Vec<Membership<f64>> = [(-1.0, 0.5, 0.7), (-0.3, 0.2, 1e-3), (0.0, 1.0, 1.0), (0.4, 3.0, 0.1)]
            .iter()
            .map(|&(c, left, right)| Membership::lr(c, left, right, shape).unwrap())
            .collect();
        let mut inputs: Vec<f64> = (-3000..=3000).map(|k| f64::from(k) * 1e-3 + 1e-4).collect();
        inputs.extend([
            -1.0,
            -0.3,
            0.0,
            -0.0,
            0.4,
            1e-300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ]);
        check(&labels, &inputs);
        assert_eq!(together(&labels, f64::INFINITY).unwrap()[..4], [0.0; 4]);
        assert!(together(&labels, f64::NAN).unwrap()[..4].iter().all(|d| d.is_nan()));
        // Not for other shapes, exponents or `f32`.
        let labels32 = [Membership::lr(0.0_f32, 1.0, 2.0, Shape::TypeIII { b: 2.0 }).unwrap(); 2];
        assert!(together(&labels32, 0.5).is_none());
        assert!(
            together(
                &[Membership::lr(0.0, 1.0, 1.0, Shape::TypeIII { b: 3.0 }).unwrap()],
                0.5
            )
            .is_none()
        );
        assert!(together(&[triangle(0.0)], 0.5).is_none());
    }

    #[test]
    fn strengths_are_products_of_label_degrees() {
        let x = [triangle(-1.0), triangle(0.0), triangle(1.0)];
        let y = [triangle(0.0), triangle(1.0)];
        let base = GridRuleBase::<f64, Const<2>, Const<5>, Const<6>>::new(&[1, 0], &[&x, &y]).unwrap();
        let state = [0.25, -0.4];
        let mut strengths = [0.0; 6];
        base.firing_strengths(&state, &mut strengths).unwrap();
        let mut labels = [0; 2];
        for (rule, &strength) in strengths.iter().enumerate() {
            base.rule_labels(rule, &mut labels).unwrap();
            let expected = x[labels[0]].degree(state[1]) * y[labels[1]].degree(state[0]);
            assert!((strength - expected).abs() < 1e-15);
            assert_eq!(base.rule_index(&labels), Some(rule));
        }
    }

    #[test]
    fn strengths_have_the_bits_of_the_products_in_input_order() {
        // Each label kind (label by label, exponential and LR lanes together) on 1 to 4 inputs of 2 to 5 labels,
        // the robot's 4 × 4 (the last input's blocks 64 long, the dispatched products) and the pendulum's 5 × 5
        // among them, at states with exact zeros, ±∞ and NaN: every strength ((1 · d1) · d2) · d3 … bit for bit.
        let lr = |c: f64, left: f64| Membership::lr(c, left, 0.7, Shape::TypeIII { b: 2.0 }).unwrap();
        let exponential = [
            Membership::sigmoid_falling(-1.0, 5.0).unwrap(),
            Membership::gaussian(-0.6, 1.0).unwrap(),
            Membership::gaussian(0.6, 1.0).unwrap(),
            Membership::sigmoid_rising(1.0, 5.0).unwrap(),
            Membership::gaussian(0.1, 0.3).unwrap(),
        ];
        let kinds = [
            [
                triangle(-1.0),
                triangle(-0.3),
                triangle(0.4),
                triangle(1.0),
                triangle(2.0),
            ],
            exponential,
            [lr(-1.0, 0.5), lr(-0.5, 0.5), lr(0.0, 0.2), lr(0.5, 1.0), lr(1.0, 0.5)],
        ];
        let states = [
            [0.1, -0.55, 0.7, 0.2],
            [0.0, -0.0, 1e-300, -3.0],
            [f64::INFINITY, f64::NEG_INFINITY, 0.5, f64::NAN],
        ];
        let shapes: [&[usize]; 6] = [&[4], &[5, 5], &[3, 2], &[2, 5, 3], &[4, 4, 4, 4], &[5, 2, 3, 2]];
        let mut paths = [0; 2];
        for labels in &kinds {
            for counts in shapes {
                let sets: Vec<&[Membership<f64>]> = counts.iter().map(|&count| &labels[..count]).collect();
                let inputs: Vec<usize> = (0..counts.len()).rev().collect();
                let base = GridRuleBase::<f64, Dyn, Dyn, Dyn>::new(&inputs, &sets).unwrap();
                for state in &states {
                    paths[usize::from(base.degrees(state).is_some())] += 1;
                    let mut strengths = vec![0.0; base.rules()];
                    base.firing_strengths(state, &mut strengths).unwrap();
                    let mut rule = vec![0; counts.len()];
                    for (j, &strength) in strengths.iter().enumerate() {
                        base.rule_labels(j, &mut rule).unwrap();
                        let expected = (0..counts.len())
                            .fold(1.0, |product, k| product * labels[rule[k]].degree(state[inputs[k]]));
                        let same = strength.to_bits() == expected.to_bits();
                        assert!(
                            same || (strength.is_nan() && expected.is_nan()),
                            "rule {j} of {counts:?}"
                        );
                    }
                }
            }
        }
        // Both paths taken: the triangles label by label, the others together.
        assert_eq!(paths, [18, 36]);
    }

    #[test]
    fn fixed_sizes_are_checked_against_the_labels() {
        let x = [triangle(0.0), triangle(1.0)];
        assert_eq!(
            GridRuleBase::<f64, Const<1>, Const<2>, Const<3>>::new(&[0], &[&x]),
            Err(Error::Dimension {
                name: "rules",
                expected: 3,
                found: 2
            })
        );
        assert!(GridRuleBase::<f64, Dyn, Dyn, Dyn>::new(&[0], &[&x]).is_ok());
        assert_eq!(
            GridRuleBase::<f64, Dyn, Dyn, Dyn>::new(&[0, 1], &[&x]),
            Err(Error::Dimension {
                name: "labels (one list per input)",
                expected: 2,
                found: 1
            })
        );
    }

    #[test]
    fn short_state_and_storage_are_rejected() {
        let x = [triangle(0.0), triangle(1.0)];
        let base = GridRuleBase::<f64, Dyn, Dyn, Dyn>::new(&[3], &[&x]).unwrap();
        let mut strengths = [0.0; 2];
        assert!(matches!(
            base.firing_strengths(&[0.0; 3], &mut strengths),
            Err(Error::Dimension { name: "state", .. })
        ));
        assert!(matches!(
            base.firing_strengths(&[0.0; 4], &mut strengths[..1]),
            Err(Error::Dimension { .. })
        ));
    }
}
