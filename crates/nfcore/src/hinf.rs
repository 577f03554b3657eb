//! The smallest feasible attenuation level γ* of the Riccati design (35): the H∞ norm of the weighted error
//! dynamics, below which (35) has no real stabilising solution.
//!
//! ```text
//! γ* = ‖Q^½ (sI − A)⁻¹ b‖∞
//! ```

use nalgebra::allocator::Allocator;
use nalgebra::{Cholesky, Complex, DefaultAllocator, Dim, DimMin, LU, OMatrix, OVector};

use crate::error::{Error, Result, all_finite};
use crate::lyapunov::{is_hurwitz, symmetric_part};
use crate::real::Real;

/// Frequency samples per decade of the γ* sweep (a 2.3 % step).
const POINTS_PER_DECADE: usize = 100;

/// Cap on the frequency samples of the γ* sweep.
const MAX_POINTS: usize = 4000;

/// Local maxima of the γ* sweep refined besides the largest sample.
const PEAKS: usize = 4;

/// Most golden-section steps of a refinement (each shrinks the bracket by 0.618).
const MAX_GOLDEN_STEPS: usize = 200;

/// The smallest feasible attenuation level of (35), the peak gain from the input `b` to the weighted error.
///
/// ```text
/// γ* = ‖Q^½ (sI − A)⁻¹ b‖∞ = sup_{ω ≥ 0} √(z(ω)* Q z(ω)),     z(ω) = (jωI − A)⁻¹ b
/// ```
///
/// The peak is found by a logarithmic sweep over ω (100 points per decade, from a tenth of a lower bound of A's
/// smallest eigenvalue modulus to ten times `‖A‖_F`, plus ω = 0), then golden-section refinement of the brackets
/// of the largest sample and of the largest local maxima. A resonance sharper than the sweep's 2.3 % step still
/// brackets its peak, as long as it is among the largest local maxima of the samples.
///
/// # Errors
/// [`Error::NonPositive`] for an empty `a`; [`Error::NonFinite`] naming `a`, `b` or `q`; for `q` not symmetric [`Error::Inconsistent`], not positive
/// definite [`Error::NonPositive`]; [`Error::NotHurwitz`] if `A` has an eigenvalue with non-negative real part.
pub fn gamma_star<T, P>(a: &OMatrix<T, P, P>, b: &OVector<T, P>, q: &OMatrix<T, P, P>) -> Result<T>
where
    T: Real,
    P: DimMin<P, Output = P>,
    DefaultAllocator: Allocator<P, P> + Allocator<P>,
{
    check_design(a, b, q)?;
    if !is_hurwitz(a) {
        return Err(Error::NotHurwitz("a"));
    }
    peak_gain(a, b, q)
}

/// Validates the design matrices: all finite, `q` symmetric positive definite.
pub(crate) fn check_design<T, P>(a: &OMatrix<T, P, P>, b: &OVector<T, P>, q: &OMatrix<T, P, P>) -> Result<()>
where
    T: Real,
    P: Dim,
    DefaultAllocator: Allocator<P, P> + Allocator<P>,
{
    if a.is_empty() {
        return Err(Error::NonPositive("order of `a`"));
    }
    crate::limits::at_most("order p (size of a)", a.nrows(), crate::limits::MAX_ORDER)?;
    all_finite("a", a.iter())?;
    all_finite("b", b.iter())?;
    all_finite("q", q.iter())?;
    let asymmetry = (q - q.transpose()).norm();
    if asymmetry > T::default_epsilon() * T::lit(1e3) * q.norm() {
        return Err(Error::Inconsistent("`q` must be symmetric (Q = Qᵀ in (35))"));
    }
    if Cholesky::new(symmetric_part(q)).is_none() {
        return Err(Error::NonPositive("eigenvalues of `q` (Q must be positive definite)"));
    }
    Ok(())
}

/// γ* for checked inputs and a Hurwitz `a`: sweep, then refine (see [`gamma_star`]).
fn peak_gain<T, P>(a: &OMatrix<T, P, P>, b: &OVector<T, P>, q: &OMatrix<T, P, P>) -> Result<T>
where
    T: Real,
    P: DimMin<P, Output = P>,
    DefaultAllocator: Allocator<P, P> + Allocator<P>,
{
    let (order, _) = a.shape_generic();
    let p = order.value();
    let q = symmetric_part(q);
    let gain = |w: T| weighted_gain(a, b, &q, w).ok_or(Error::Singular("jωI − A"));

    // Every eigenvalue modulus lies in [|det A| / ‖A‖^(p−1), ‖A‖]: sweep a decade beyond each end.
    let norm = a.norm();
    let determinant = LU::new(a.clone()).determinant().abs();
    let smallest = determinant / norm.powi(i32::try_from(p).unwrap_or(i32::MAX) - 1);
    let (low, high) = (smallest * T::lit(0.1), norm * T::lit(10.0));
    if !(low > T::zero() && high > low && high.is_finite()) {
        return Err(Error::NotHurwitz("a"));
    }
    let decades = (high / low).log10();
    let points = (decades * T::lit(POINTS_PER_DECADE as f64))
        .ceil()
        .to_subset()
        .map_or(MAX_POINTS, |n: f64| (n as usize).clamp(2, MAX_POINTS));
    let ratio = (high / low).ln() / T::lit(points as f64);
    // Sample 0 is ω = 0, sample i ≥ 1 is low·e^((i−1)·ratio).
    let frequency = |i: usize| match i {
        0 => T::zero(),
        _ => low * (ratio * T::lit((i - 1) as f64)).exp(),
    };
    let last = points + 1;

    // The largest sample and the largest clear local maxima; ω = 0 counts when the gain falls from it (the gain
    // is even in ω). Rounding noise on flat stretches is no peak.
    let mut largest = (T::zero(), 0);
    let mut peaks = [(-T::one(), usize::MAX); PEAKS];
    let noise = T::default_epsilon() * T::lit(16.0);
    let (mut before, mut current) = (None, gain(T::zero())?);
    for i in 0..=last {
        let after = if i < last { Some(gain(frequency(i + 1))?) } else { None };
        if current > largest.0 {
            largest = (current, i);
        }
        let low_side = before.unwrap_or(current).min(after.unwrap_or(current));
        let high_side = before.unwrap_or(current).max(after.unwrap_or(current));
        let is_peak = current >= high_side && (before.is_none() || current - low_side > noise * current);
        if is_peak {
            let smallest = peaks.iter_mut().reduce(|x, y| if y.0 < x.0 { y } else { x });
            if let Some(slot) = smallest.filter(|slot| current > slot.0) {
                *slot = (current, i);
            }
        }
        before = Some(current);
        current = after.unwrap_or(current);
    }

    let mut peak = largest.0;
    for &(_, i) in peaks.iter().chain(core::iter::once(&largest)) {
        if i == usize::MAX {
            continue;
        }
        let lower = frequency(i.saturating_sub(1));
        let upper = frequency((i + 1).min(last));
        peak = peak.max(golden_section(&gain, lower, upper)?);
    }
    Ok(peak.sqrt())
}

/// The largest value of `gain` on `[lower, upper]` by golden-section search, to a relative width of `√ε`.
fn golden_section<T: Real>(gain: &impl Fn(T) -> Result<T>, lower: T, upper: T) -> Result<T> {
    let ratio = (T::lit(5.0).sqrt() - T::one()) * T::lit(0.5);
    let tolerance = T::default_epsilon().sqrt();
    let (mut lo, mut hi) = (lower, upper);
    let mut left = hi - (hi - lo) * ratio;
    let mut right = lo + (hi - lo) * ratio;
    let (mut g_left, mut g_right) = (gain(left)?, gain(right)?);
    let mut best = gain(lo)?.max(gain(hi)?).max(g_left).max(g_right);
    for _ in 0..MAX_GOLDEN_STEPS {
        if hi - lo <= tolerance * hi {
            break;
        }
        if g_left >= g_right {
            hi = right;
            (right, g_right) = (left, g_left);
            left = hi - (hi - lo) * ratio;
            g_left = gain(left)?;
        } else {
            lo = left;
            (left, g_left) = (right, g_right);
            right = lo + (hi - lo) * ratio;
            g_right = gain(right)?;
        }
        best = best.max(g_left).max(g_right);
    }
    Ok(best)
}

/// `z* Q z` with `z = (jωI − A)⁻¹ b`, by complex LU; `None` if `jωI − A` is singular.
///
/// With `z = x + j y` and `Q` symmetric, `z* Q z = xᵀ Q x + yᵀ Q y`: no square root of `Q` is needed.
fn weighted_gain<T, P>(a: &OMatrix<T, P, P>, b: &OVector<T, P>, q: &OMatrix<T, P, P>, w: T) -> Option<T>
where
    T: Real,
    P: DimMin<P, Output = P>,
    DefaultAllocator: Allocator<P, P> + Allocator<P>,
{
    let mut resolvent = a.map(|v| Complex::new(-v, T::zero()));
    for i in 0..resolvent.nrows() {
        if let Some(d) = resolvent.get_mut((i, i)) {
            d.im = w;
        }
    }
    let z = LU::new(resolvent).solve(&b.map(|v| Complex::new(v, T::zero())))?;
    let (x, y) = (z.map(|v| v.re), z.map(|v| v.im));
    let value = x.dot(&(q * &x)) + y.dot(&(q * &y));
    value.is_finite().then_some(value)
}
