//! Whether the error dynamics (24) of a subsystem are stable: the polynomial
//!
//! ```text
//! s^p + α_p s^(p−1) + … + α_2 s + α_1          (α_1 multiplies the position error)
//! ```
//!
//! must be Hurwitz (every root in the open left half plane). All coefficients positive is necessary but, for
//! `p ≥ 3`, not enough: `s³ + s² + s + 100` (`alpha = [100, 1, 1]`) has the roots `1.96 ± 4.06j`. The decision is
//! Routh's test (exact up to rounding, no roots needed); a polynomial that fails it is reported with its root of
//! largest real part, found by the Durand–Kerner iteration. No allocation for `Const` sizes.

use nalgebra::allocator::Allocator;
use nalgebra::{Complex, DefaultAllocator, Dim, OVector};

use crate::error::{Error, Result, all_finite};
use crate::limits::{MAX_ORDER, at_most};
use crate::real::Real;

/// Durand–Kerner steps for the reported root; the iteration converges in a few dozen for well-separated roots.
const ROOT_STEPS: usize = 500;

/// Checks that `alpha` (α_1 first) gives Hurwitz error dynamics for subsystem `subsystem`.
///
/// # Errors
/// [`Error::NonFinite`] naming `alpha`, [`Error::OutOfRange`] for an order outside `1..=MAX_ORDER`,
/// [`Error::NotHurwitzRoot`] with the subsystem and the root of largest real part.
pub fn check_hurwitz<T, P>(alpha: &OVector<T, P>, subsystem: usize) -> Result<()>
where
    T: Real,
    P: Dim,
    DefaultAllocator: Allocator<P>,
{
    all_finite("alpha", alpha.iter())?;
    at_most("order p (length of alpha)", alpha.len(), MAX_ORDER)?;
    if routh_stable(alpha) {
        return Ok(());
    }
    let (re, im) = rightmost_root(alpha);
    Err(Error::NotHurwitzRoot {
        name: "alpha",
        subsystem,
        re,
        im,
    })
}

/// The coefficient of `s^(p−k)`: 1 for `k = 0`, else `α_(p+1−k)`.
fn coefficient<T: Real, P: Dim>(alpha: &OVector<T, P>, k: usize) -> T
where
    DefaultAllocator: Allocator<P>,
{
    let p = alpha.len();
    match k {
        0 => T::one(),
        k if k <= p => alpha.get(p - k).copied().unwrap_or_else(T::zero),
        _ => T::zero(),
    }
}

/// Routh's test: every entry of the first column of the Routh array is positive. Two rows of the array are kept,
/// each at most `p` long, and the next row is written over the older one.
fn routh_stable<T: Real, P: Dim>(alpha: &OVector<T, P>) -> bool
where
    DefaultAllocator: Allocator<P>,
{
    let (order, _) = alpha.shape_generic();
    let p = order.value();
    let mut upper = OVector::<T, P>::zeros_generic(order, nalgebra::U1);
    let mut lower = OVector::<T, P>::zeros_generic(order, nalgebra::U1);
    for (k, (u, l)) in upper.iter_mut().zip(lower.iter_mut()).enumerate() {
        *u = coefficient(alpha, 2 * k);
        *l = coefficient(alpha, 2 * k + 1);
    }
    // p + 1 rows: the two written, then p − 1 more.
    for _ in 1..p {
        let (head, pivot) = (upper.get(0).copied(), lower.get(0).copied());
        let (Some(head), Some(pivot)) = (head, pivot) else {
            return false;
        };
        if !pivot.is_finite() || pivot <= T::zero() {
            return false;
        }
        for k in 0..p {
            let next = |v: &OVector<T, P>| v.get(k + 1).copied().unwrap_or_else(T::zero);
            let value = (pivot * next(&upper) - head * next(&lower)) / pivot;
            if let Some(slot) = upper.get_mut(k) {
                *slot = value;
            }
        }
        core::mem::swap(&mut upper, &mut lower);
    }
    lower.get(0).is_some_and(|&last| last > T::zero() && last.is_finite())
        && upper.get(0).is_some_and(|&first| first > T::zero())
}

/// The root of largest real part, as `(re, |im|)` in `f64`, by the Durand–Kerner iteration (`(NaN, NaN)` if it
/// does not settle, which does not affect the decision).
fn rightmost_root<T: Real, P: Dim>(alpha: &OVector<T, P>) -> (f64, f64)
where
    DefaultAllocator: Allocator<P>,
{
    let (order, _) = alpha.shape_generic();
    let p = order.value();
    let radius = T::one() + alpha.iter().fold(T::zero(), |m, &a| m.max(a.abs()));
    let seed = Complex::new(T::lit(0.4), T::lit(0.9));
    let mut roots =
        OVector::<Complex<T>, P>::from_element_generic(order, nalgebra::U1, Complex::new(T::one(), T::zero()));
    let mut power = Complex::new(T::one(), T::zero());
    for root in roots.iter_mut() {
        power *= seed;
        *root = power * radius;
    }
    let evaluate = |z: Complex<T>| {
        (0..=p).fold(Complex::new(T::zero(), T::zero()), |acc, k| {
            acc * z + coefficient(alpha, k)
        })
    };
    for _ in 0..ROOT_STEPS {
        let mut largest = T::zero();
        for k in 0..p {
            let Some(&z) = roots.get(k) else { continue };
            let mut denominator = Complex::new(T::one(), T::zero());
            for (j, &other) in roots.iter().enumerate() {
                if j != k {
                    denominator *= z - other;
                }
            }
            let step = evaluate(z) / denominator;
            if let Some(slot) = roots.get_mut(k) {
                *slot = z - step;
            }
            largest = largest.max(modulus(step) / (T::one() + modulus(z)));
        }
        if largest <= T::default_epsilon() {
            break;
        }
    }
    roots
        .iter()
        .filter(|z| z.re.is_finite() && z.im.is_finite())
        .max_by(|a, b| a.re.partial_cmp(&b.re).unwrap_or(core::cmp::Ordering::Equal))
        .map_or((f64::NAN, f64::NAN), |z| (z.re.to_f64(), z.im.abs().to_f64()))
}

/// `|z|`.
fn modulus<T: Real>(z: Complex<T>) -> T {
    (z.re * z.re + z.im * z.im).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DVector, Vector2, Vector3};

    /// Hurwitz exactly when every root is in the left half plane, for random roots built into polynomials.
    #[test]
    fn routh_agrees_with_the_roots() {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut uniform = |lo: f64, hi: f64| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            lo + (hi - lo) * ((state >> 11) as f64 / (1u64 << 53) as f64)
        };
        for _ in 0..2000 {
            let pairs = 1 + (uniform(0.0, 3.0) as usize);
            let mut poly = vec![1.0]; // highest power first
            let mut rightmost = f64::NEG_INFINITY;
            for _ in 0..pairs {
                let (re, im) = (uniform(-5.0, 2.0), uniform(0.0, 5.0));
                rightmost = rightmost.max(re);
                let factor = [1.0, -2.0 * re, re * re + im * im];
                let mut product = vec![0.0; poly.len() + 2];
                for (i, x) in poly.iter().enumerate() {
                    for (j, y) in factor.iter().enumerate() {
                        product[i + j] += x * y;
                    }
                }
                poly = product;
            }
            if rightmost.abs() < 1e-3 {
                continue;
            }
            let alpha = DVector::from_iterator(poly.len() - 1, poly.iter().skip(1).rev().copied());
            let result = check_hurwitz(&alpha, 3);
            assert_eq!(result.is_ok(), rightmost < 0.0, "{poly:?}: {result:?}");
            if let Err(Error::NotHurwitzRoot { subsystem, re, .. }) = result {
                assert_eq!(subsystem, 3);
                assert!(
                    (re - rightmost).abs() < 1e-6 * (1.0 + rightmost.abs()),
                    "{re} vs {rightmost}"
                );
            }
        }
    }

    #[test]
    fn positive_coefficients_are_not_enough() {
        // The roots themselves are checked where a design reports them (tests/validation.rs).
        assert!(matches!(
            check_hurwitz(&Vector3::new(100.0, 1.0, 1.0), 0),
            Err(Error::NotHurwitzRoot {
                name: "alpha",
                subsystem: 0,
                ..
            })
        ));
        assert!(check_hurwitz(&Vector2::new(100.0, 65.0), 0).is_ok());
        assert!(check_hurwitz(&Vector2::new(10.0_f32, 100.0), 0).is_ok());
        assert!(matches!(
            check_hurwitz(&Vector2::new(-1.0, 1.0), 1),
            Err(Error::NotHurwitzRoot { subsystem: 1, .. })
        ));
        assert!(matches!(
            check_hurwitz(&Vector2::new(1.0, 0.0), 0),
            Err(Error::NotHurwitzRoot { .. })
        ));
        assert_eq!(
            check_hurwitz(&Vector2::new(f64::NAN, 1.0), 0),
            Err(Error::NonFinite("alpha"))
        );
        assert!(matches!(
            check_hurwitz(&DVector::from_element(MAX_ORDER + 1, 1.0), 0),
            Err(Error::OutOfRange { .. })
        ));
        assert!(check_hurwitz(&DVector::from_element(1, 2.0), 0).is_ok());
    }
}
