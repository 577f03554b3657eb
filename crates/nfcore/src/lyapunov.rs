//! The Lyapunov equation `Fᵀ X + X F + C = 0` and the Hurwitz test built on it: the inner solver of the Riccati
//! design (35) and of the γ* computation.

use nalgebra::allocator::Allocator;
use nalgebra::{Cholesky, DefaultAllocator, Dim, DimMin, LU, OMatrix};

use crate::real::Real;

/// Most squarings in the Smith iteration: the series then holds 2⁶⁴ terms.
const MAX_DOUBLINGS: usize = 64;

/// `½ (M + Mᵀ)`.
pub(crate) fn symmetric_part<T, P>(m: &OMatrix<T, P, P>) -> OMatrix<T, P, P>
where
    T: Real,
    P: Dim,
    DefaultAllocator: Allocator<P, P>,
{
    (m + m.transpose()) * T::lit(0.5)
}

/// Whether every eigenvalue of `f` has a negative real part (Lyapunov's test, no eigenvalues needed): the
/// solution `X` of `Fᵀ X + X F + I = 0` exists and is positive definite exactly when `F` is Hurwitz.
///
/// The trace, the sum of the eigenvalues, must be negative first: with eigenvalues some 10²⁹ apart the Smith
/// iteration can round its way to a positive definite `X` that does not solve the equation.
pub(crate) fn is_hurwitz<T, P>(f: &OMatrix<T, P, P>) -> bool
where
    T: Real,
    P: DimMin<P, Output = P>,
    DefaultAllocator: Allocator<P, P> + Allocator<P>,
{
    let (order, _) = f.shape_generic();
    f.trace() < T::zero()
        && lyapunov(f, &OMatrix::identity_generic(order, order)).is_some_and(|x| Cholesky::new(x).is_some())
}

/// The solution `X` of the Lyapunov equation `Fᵀ X + X F + C = 0` for a Hurwitz `F`; `None` if `F` is not.
///
/// Cayley transform with the shift `s > 0`, then the squared Smith iteration:
///
/// ```text
/// M = (F − sI)⁻¹,   S = M (F + sI),   W = 2s Mᵀ C M,      X = Sᵀ X S + W = Σ_k (Sᵀ)^k W S^k
/// X₀ = W, S₀ = S,   X_{j+1} = X_j + S_jᵀ X_j S_j,   S_{j+1} = S_j²
/// ```
///
/// The eigenvalues of `S` are `(λ + s)/(λ − s)`, inside the unit circle exactly when `Re λ < 0`, so the series
/// converges if and only if `F` is Hurwitz. After `j` squarings the rest of the series is `S_jᵀ X S_j`, below
/// `‖S_j‖²_F ‖X‖`: the iteration stops when `‖S_j‖²_F` reaches the rounding level. The shift is the geometric
/// mean of the eigenvalue moduli, `|det F|^(1/p)`, which minimises the largest `|(λ + s)/(λ − s)|` for real
/// eigenvalues.
pub(crate) fn lyapunov<T, P>(f: &OMatrix<T, P, P>, c: &OMatrix<T, P, P>) -> Option<OMatrix<T, P, P>>
where
    T: Real,
    P: DimMin<P, Output = P>,
    DefaultAllocator: Allocator<P, P> + Allocator<P>,
{
    let (order, _) = f.shape_generic();
    let p = order.value();
    let determinant = LU::new(f.clone()).determinant().abs();
    let mut shift = determinant.powf(T::lit(p as f64).recip());
    if !(shift.is_finite() && shift > T::zero()) {
        // Singular (so not Hurwitz) or out of range: any positive shift keeps the test exact.
        shift = f.norm() / T::lit(p as f64).sqrt();
    }
    if !(shift.is_finite() && shift > T::zero()) {
        return None;
    }
    let identity = OMatrix::<T, P, P>::identity_generic(order, order);
    let m = LU::new(f - &identity * shift).try_inverse()?;
    let mut s = &m * (f + &identity * shift);
    let mut x = symmetric_part(&(m.transpose() * c * &m)) * (shift + shift);
    for _ in 0..MAX_DOUBLINGS {
        let tail = s.transpose() * &x * &s;
        x = symmetric_part(&(x + tail));
        s = &s * &s;
        let contraction = s.norm_squared();
        if !contraction.is_finite() || !x.iter().all(|v| v.is_finite()) {
            return None;
        }
        if contraction <= T::default_epsilon() {
            return Some(x);
        }
    }
    None
}
