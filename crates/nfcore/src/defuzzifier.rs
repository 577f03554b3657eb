//! The numerical defuzzifiers of the standalone FS-RCA: centre of area (9) and max criterion (11), evaluated on a
//! uniform [`OutputGrid`] of the aggregated output set (see docs/paper-notes.md, "centre of area (9) and max
//! criterion (11)").
//!
//! The LMOM singletons make the output set (8) a set of isolated points, on which an area or a maximum over an
//! interval is degenerate, so these two use the aggregated set of the min implication and the max T-conorm:
//!
//! ```text
//! F(u) = max_j ω^j · min(A^j, B̃^j(u))                                                   (6), (8) with I = min
//! ```
//!
//! The closed-form centre average (10), the controller's defuzzifier, stays with the system in [`crate::fsrca`].

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim};

use crate::error::{Error, Result, finite, same_size};
use crate::fsrca::FuzzySystem;
use crate::limits::{MAX_GRID_EVALUATIONS, MAX_GRID_POINTS};
use crate::real::Real;

/// A uniform grid over the output interval `[lo, hi]` for the numerical defuzzifiers (9) and (11).
///
/// ```text
/// u_i = lo + i·h,   i = 0, …, points − 1,   h = (hi − lo) / (points − 1)   (the resolution)
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutputGrid<T> {
    lo: T,
    hi: T,
    points: usize,
}

impl<T: Real> OutputGrid<T> {
    /// `points` equally spaced points from `lo` to `hi`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a non-finite bound or width `hi − lo`, [`Error::Inconsistent`] unless `lo < hi`,
    /// [`Error::OutOfRange`] for fewer than 2 or more than [`MAX_GRID_POINTS`] points.
    pub fn new(lo: T, hi: T, points: usize) -> Result<Self> {
        finite("output interval lo", lo)?;
        finite("output interval hi", hi)?;
        if lo >= hi {
            return Err(Error::Inconsistent("the output interval needs lo < hi"));
        }
        finite("output interval width hi - lo", hi - lo)?;
        if !(2..=MAX_GRID_POINTS).contains(&points) {
            return Err(Error::OutOfRange {
                name: "grid points",
                value: points as f64,
                min: 2.0,
                max: MAX_GRID_POINTS as f64,
            });
        }
        Ok(Self { lo, hi, points })
    }

    /// The lower end `lo`.
    pub fn lo(&self) -> T {
        self.lo
    }

    /// The upper end `hi`.
    pub fn hi(&self) -> T {
        self.hi
    }

    /// The number of grid points.
    pub fn points(&self) -> usize {
        self.points
    }

    /// The resolution `h = (hi − lo) / (points − 1)`.
    pub fn resolution(&self) -> T {
        (self.hi - self.lo) / T::lit((self.points - 1) as f64)
    }

    /// The grid point `u_i = lo + i·h`.
    pub fn point(&self, i: usize) -> T {
        self.lo + self.resolution() * T::lit(i as f64)
    }
}

impl<T, K, L, M> FuzzySystem<T, K, L, M>
where
    T: Real,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: Allocator<K> + Allocator<L> + Allocator<M>,
{
    /// The aggregated output set `F(u) = max_j ω^j min(A^j, B̃^j(u))` (min implication, max T-conorm, (6) and (8)
    /// with `I = min`) at `u`, for firing strengths `strengths` already computed (e.g. by
    /// [`Self::firing_strengths`]). The basis of [`Self::centre_of_area`] and [`Self::max_criterion`].
    ///
    /// # Errors
    /// [`Error::Dimension`] unless `strengths` is `m` long.
    pub fn aggregated_set(&self, strengths: &[T], u: T) -> Result<T> {
        same_size("firing strengths", self.rules(), strengths.len())?;
        Ok(self.aggregate(strengths, u))
    }

    /// Centre-of-area defuzzification (9) of the aggregated set `F` (see [`Self::aggregated_set`]), integrated by
    /// the trapezoid rule on `grid`.
    ///
    /// ```text
    /// u = ∫ F(u) u du / ∫ F(u) du  ≈  Σ_i w_i F(u_i) u_i / Σ_i w_i F(u_i),   w_0 = w_last = ½, else 1     (9)
    /// ```
    ///
    /// The part of `F` outside `[lo, hi]` is ignored. Accuracy, with the resolution `h = (hi − lo)/(points − 1)`:
    /// the error is of order `h²` where the grid resolves `F` (its pieces are smooth on the scale `h`, e.g.
    /// `h` well below every `β^j a^j`), and of order `h` at edges steeper than the grid (a TYPE I consequent
    /// clipped at a small `A` ends in a ramp about `A β a / b` wide). In every case each trapezoid cell errs by
    /// at most `h` times the oscillation of `F (u − u_COA)` on it. Cost: `points · m` consequent evaluations.
    /// `strengths` (`m` long) receives the firing strengths.
    ///
    /// # Errors
    /// As [`Self::centre_average`]; [`Error::Inconsistent`] if `F` vanishes at every grid point (the interval
    /// misses every fired rule's support).
    pub fn centre_of_area(&self, state: &[T], strengths: &mut [T], grid: &OutputGrid<T>) -> Result<T> {
        self.check_work(grid)?;
        self.fire_any(state, strengths)?;
        let (lo, h, last) = (grid.lo(), grid.resolution(), grid.points() - 1);
        // Compensated sums: an f32 sum over thousands of points would otherwise lose digits.
        let mut moment = CompensatedSum::default();
        let mut area = CompensatedSum::default();
        for i in 0..grid.points() {
            let weight = if i == 0 || i == last { T::lit(0.5) } else { T::one() };
            let index = T::lit(i as f64);
            let f = weight * self.aggregate(strengths, lo + h * index);
            // Moments about lo, in units of h: keeps the sum accurate for an interval far from zero.
            moment.add(f * index);
            area.add(f);
        }
        let (moment, area) = (moment.sum, area.sum);
        if area <= T::zero() {
            return Err(Error::Inconsistent(
                "the aggregated output set vanishes on the whole output grid: widen [lo, hi]",
            ));
        }
        let u = lo + h * (moment / area);
        finite("defuzzified output u", u)
    }

    /// Max-criterion defuzzification (11) of the aggregated set `F` (see [`Self::aggregated_set`]) on `grid`: the
    /// mean of the grid points at which `F` attains its largest grid value (mean of maxima).
    ///
    /// ```text
    /// u = mean { u_i : F(u_i) = max_k F(u_k) }                                                      (11)
    /// ```
    ///
    /// The maximum of `F` is `max_j ω^j A^j`, reached on that rule's whole α-cut, so (11) alone does not pick a
    /// point: the mean of maxima is the centre of that plateau to within the resolution `h`, and the mean of
    /// all plateaus if rules tie. Cost: `points · m` consequent evaluations. `strengths` (`m` long) receives
    /// the firing strengths.
    ///
    /// # Errors
    /// As [`Self::centre_of_area`].
    pub fn max_criterion(&self, state: &[T], strengths: &mut [T], grid: &OutputGrid<T>) -> Result<T> {
        self.check_work(grid)?;
        self.fire_any(state, strengths)?;
        let (lo, h) = (grid.lo(), grid.resolution());
        let mut best = T::zero();
        // Indices of the maxima, summed exactly: at most 2^64 indices below 2^64.
        let mut index_sum: u128 = 0;
        let mut count: u128 = 0;
        for i in 0..grid.points() {
            let f = self.aggregate(strengths, lo + h * T::lit(i as f64));
            if f > best {
                best = f;
                index_sum = i as u128;
                count = 1;
            } else if f == best && count > 0 {
                index_sum += i as u128;
                count += 1;
            }
        }
        if count == 0 {
            return Err(Error::Inconsistent(
                "the aggregated output set vanishes on the whole output grid: widen [lo, hi]",
            ));
        }
        let mean_index = T::lit(index_sum as f64 / count as f64);
        finite("defuzzified output u", lo + h * mean_index)
    }

    /// `F(u)` for strengths of the right length.
    #[inline]
    pub(crate) fn aggregate(&self, strengths: &[T], u: T) -> T {
        let mut f = T::zero();
        for (j, (&a, &omega)) in strengths.iter().zip(self.stage_two_credits().iter()).enumerate() {
            if a > T::zero()
                && let Some(set) = self.consequent(j)
            {
                f = f.max(omega * a.min(set.degree(self.shape(), u)));
            }
        }
        f
    }

    /// [`Error::OutOfRange`] naming `grid points` unless `points · rules ≤ MAX_GRID_EVALUATIONS`, so that a
    /// numerical defuzzification is bounded work.
    fn check_work(&self, grid: &OutputGrid<T>) -> Result<()> {
        let max = MAX_GRID_EVALUATIONS / self.rules().max(1);
        crate::limits::at_most(
            "grid points (points * rules <= MAX_GRID_EVALUATIONS)",
            grid.points(),
            max,
        )
    }

    /// The firing strengths, and [`Error::NoRuleFired`] unless some rule fires with a nonzero credit.
    pub(crate) fn fire_any(&self, state: &[T], strengths: &mut [T]) -> Result<()> {
        self.firing_strengths(state, strengths)?;
        let weight = strengths
            .iter()
            .zip(self.stage_two_credits().iter())
            .fold(T::zero(), |sum, (&a, &omega)| sum + omega * a);
        if weight > T::zero() {
            Ok(())
        } else {
            Err(Error::NoRuleFired)
        }
    }
}

/// Kahan's compensated summation: the rounding error of each addition is carried into the next.
struct CompensatedSum<T> {
    sum: T,
    carry: T,
}

impl<T: Real> Default for CompensatedSum<T> {
    fn default() -> Self {
        Self {
            sum: T::zero(),
            carry: T::zero(),
        }
    }
}

impl<T: Real> CompensatedSum<T> {
    #[inline]
    fn add(&mut self, value: T) {
        let corrected = value - self.carry;
        let sum = self.sum + corrected;
        self.carry = (sum - self.sum) - corrected;
        self.sum = sum;
    }
}
