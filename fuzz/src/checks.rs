//! Independent checks of results: Hurwitz by the eigenvalues of nalgebra's Schur form (not the crate's own
//! test), the Riccati residual recomputed in f64, positive definiteness by Cholesky.

use nalgebra::{DMatrix, Schur};

/// The largest real part of the eigenvalues of `a` and the spectral radius, or `None` where the Schur form
/// does not converge in bounded iterations (or the matrix is not finite).
pub fn spectral_abscissa(a: &DMatrix<f64>) -> Option<(f64, f64)> {
    if !a.iter().all(|v| v.is_finite()) {
        return None;
    }
    let schur = Schur::try_new(a.clone(), f64::EPSILON, 10_000)?;
    let eigenvalues = schur.complex_eigenvalues();
    let abscissa = eigenvalues.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
    let radius = eigenvalues.iter().map(|l| l.norm()).fold(0.0, f64::max);
    (abscissa.is_finite() && radius.is_finite()).then_some((abscissa, radius))
}

/// The companion matrix of `s^p + α_p s^(p−1) + … + α_1` (α_1 first), built here, not by the crate.
pub fn companion(alpha: &[f64]) -> DMatrix<f64> {
    let p = alpha.len();
    DMatrix::from_fn(p, p, |r, c| {
        if r + 1 == p {
            -alpha[c]
        } else if c == r + 1 {
            1.0
        } else {
            0.0
        }
    })
}

/// Whether `s^p + α_p s^(p−1) + … + α_1` is certainly not Hurwitz, by conditions that rounding cannot fake: a
/// coefficient that is not positive (every Hurwitz polynomial has positive coefficients), and for p = 3 the
/// Routh condition `α_3 α_2 > α_1` failing by more than a relative 10⁻⁹. `false` means "not shown unstable".
/// (Eigenvalues are no ground truth here: those of a companion matrix with a repeated root are accurate only to
/// about `ε^(1/p)`.)
pub fn certainly_unstable(alpha: &[f64]) -> bool {
    if alpha.iter().any(|&a| a.is_finite() && a <= 0.0) {
        return true;
    }
    match *alpha {
        [a1, a2, a3] if a1.is_finite() && a2.is_finite() && a3.is_finite() => a3 * a2 < a1 * (1.0 - 1e-9),
        _ => false,
    }
}

/// Whether the square matrix `a` is certainly not Hurwitz: its trace (the sum of its eigenvalues) is not
/// negative beyond rounding, or its eigenvalues (Schur form, for orders up to 3 whose eigenvalues are accurate
/// to about `ε^(1/3)`) include one with real part above 10⁻³ of the spectral radius.
pub fn certainly_not_hurwitz(a: &DMatrix<f64>) -> bool {
    if !a.iter().all(|v| v.is_finite()) {
        return false;
    }
    let trace = a.trace();
    let magnitude: f64 = a.diagonal().iter().map(|v| v.abs()).sum();
    if trace >= -1e-12 * magnitude {
        return true;
    }
    a.nrows() <= 3 && spectral_abscissa(a).is_some_and(|(abscissa, radius)| abscissa > 1e-3 * radius)
}

/// The relative residual `‖AᵀP + PA + ρ⁻² P b bᵀ P + Q‖_F / ‖Q‖_F` of (35) in f64, and the scale of the
/// terms `(2‖A‖‖P‖ + ‖P‖²/ρ² + ‖Q‖)/‖Q‖` that bounds its rounding.
pub fn riccati_residual(a: &DMatrix<f64>, q: &DMatrix<f64>, p: &DMatrix<f64>, rho: f64) -> (f64, f64) {
    let n = a.nrows();
    let pb = p.column(n - 1).into_owned();
    let gain = 1.0 / (rho * rho);
    let residual = a.transpose() * p + p * a + &pb * pb.transpose() * gain + q;
    let qn = q.norm();
    let scale = (2.0 * a.norm() * p.norm() + p.norm() * p.norm() * gain + qn) / qn;
    (residual.norm() / qn, scale)
}
