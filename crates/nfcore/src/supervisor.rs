//! The nonsingularity supervisor (§4.2, docs/design.md §3): keeps the estimated decoupling matrix Ĝ invertible, with a
//! margin, before (32) is solved.
//!
//! ```text
//! symmetric positive definite:  S = (Ĝ + Ĝᵀ)/2 = V diag(λ) Vᵀ;  if min λ < δ:  Ĝ ← V diag(max(λ, δ)) Vᵀ
//! general:                      D_ii ← max(D_ii, δ_D);  if σ_min(Ĝ) < δ_G:  Ĝ ← D + κ C, the largest κ ∈ [0, 1]
//!                               with σ_min(D + κ C) ≥ δ_G (bisection)
//! ```
//!
//! Raising eigenvalues, rather than clipping singular values, also catches an invertible Ĝ whose symmetric part
//! has a wrong-sign eigenvalue: with G = M⁻¹ positive definite such a Ĝ inverts the sign of the control.

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OMatrix};

use crate::error::{Error, Result, positive};
use crate::linalg::{min_eigenvalue, symmetric_eigen};
use crate::real::Real;

/// Bisection steps for the coupling scale κ of the general mode: κ is found to `2⁻²⁴`.
const KAPPA_STEPS: usize = 24;

/// How the supervisor keeps Ĝ nonsingular.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Supervisor<T> {
    /// For plants whose G is symmetric positive definite (the robot's `M⁻¹`, the pendulum's `g > 0`): the
    /// eigenvalues of Ĝ's symmetric part are kept at or above `delta`.
    SymmetricPositiveDefinite {
        /// The eigenvalue floor `δ > 0`.
        delta: T,
    },
    /// For plants whose G is only known nonsingular with a positive diagonal.
    General {
        /// The floor `δ_D > 0` of each diagonal entry.
        delta_diagonal: T,
        /// The floor `δ_G ∈ (0, δ_D]` of the smallest singular value.
        delta_singular: T,
    },
}

/// What the supervisor did in one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Intervention<T> {
    /// Eigenvalues raised to δ (symmetric mode) or diagonal entries raised to δ_D (general mode).
    pub raised: usize,
    /// The coupling scale κ applied in the general mode; 1 when the off-diagonal part was kept whole.
    pub coupling_scale: T,
}

impl<T: Real> Intervention<T> {
    /// Whether Ĝ was changed at all.
    pub fn intervened(&self) -> bool {
        self.raised > 0 || self.coupling_scale < T::one()
    }
}

impl<T: Real> Supervisor<T> {
    /// Checks the margins.
    ///
    /// # Errors
    /// [`Error::NonPositive`] or [`Error::NonFinite`] naming the margin; [`Error::OutOfRange`] if
    /// `delta_singular > delta_diagonal` (then κ = 0 could not restore the margin).
    pub fn validate(&self) -> Result<()> {
        match *self {
            Supervisor::SymmetricPositiveDefinite { delta } => positive("supervisor delta", delta).map(|_| ()),
            Supervisor::General {
                delta_diagonal,
                delta_singular,
            } => {
                positive("supervisor delta_diagonal", delta_diagonal)?;
                positive("supervisor delta_singular", delta_singular)?;
                if delta_singular > delta_diagonal {
                    return Err(Error::OutOfRange {
                        name: "supervisor delta_singular",
                        value: delta_singular.to_f64(),
                        min: 0.0,
                        max: delta_diagonal.to_f64(),
                    });
                }
                Ok(())
            }
        }
    }

    /// Replaces `g` (the estimate Ĝ) by the supervised matrix, using `scratch` and `vectors` as workspace.
    #[cfg_attr(feature = "std", inline(always))] // Into the dispatched step (see `controller::measured_step`).
    pub fn supervise<N: Dim>(
        &self,
        g: &mut OMatrix<T, N, N>,
        scratch: &mut OMatrix<T, N, N>,
        vectors: &mut OMatrix<T, N, N>,
    ) -> Intervention<T>
    where
        DefaultAllocator: Allocator<N, N>,
    {
        match *self {
            Supervisor::SymmetricPositiveDefinite { delta } => raise_eigenvalues(g, scratch, vectors, delta),
            Supervisor::General {
                delta_diagonal,
                delta_singular,
            } => shrink_coupling(g, scratch, vectors, delta_diagonal, delta_singular),
        }
    }
}

fn raise_eigenvalues<T: Real, N: Dim>(
    g: &mut OMatrix<T, N, N>,
    scratch: &mut OMatrix<T, N, N>,
    vectors: &mut OMatrix<T, N, N>,
    delta: T,
) -> Intervention<T>
where
    DefaultAllocator: Allocator<N, N>,
{
    let n = g.nrows();
    let keep = Intervention {
        raised: 0,
        coupling_scale: T::one(),
    };
    if n == 1 {
        if g[(0, 0)] >= delta {
            return keep;
        }
        g[(0, 0)] = delta;
        return Intervention { raised: 1, ..keep };
    }
    for i in 0..n {
        for j in 0..n {
            scratch[(i, j)] = (g[(i, j)] + g[(j, i)]) * T::lit(0.5);
        }
    }
    symmetric_eigen(scratch, vectors);
    let raised = (0..n).filter(|&i| scratch[(i, i)] < delta).count();
    if raised == 0 {
        return keep;
    }
    // Ĝ ← V diag(max(λ, δ)) Vᵀ
    for i in 0..n {
        for j in 0..n {
            let mut acc = T::zero();
            for k in 0..n {
                acc += vectors[(i, k)] * scratch[(k, k)].max(delta) * vectors[(j, k)];
            }
            g[(i, j)] = acc;
        }
    }
    Intervention { raised, ..keep }
}

/// `σ_min(D + κC)²`, the smallest eigenvalue of `(D + κC)ᵀ(D + κC)`.
fn min_singular_squared<T: Real, N: Dim>(
    g: &OMatrix<T, N, N>,
    kappa: T,
    scratch: &mut OMatrix<T, N, N>,
    vectors: &mut OMatrix<T, N, N>,
) -> T
where
    DefaultAllocator: Allocator<N, N>,
{
    let n = g.nrows();
    let entry = |i: usize, j: usize| if i == j { g[(i, j)] } else { kappa * g[(i, j)] };
    for i in 0..n {
        for j in 0..n {
            let mut acc = T::zero();
            for k in 0..n {
                acc += entry(k, i) * entry(k, j);
            }
            scratch[(i, j)] = acc;
        }
    }
    min_eigenvalue(scratch, vectors)
}

fn shrink_coupling<T: Real, N: Dim>(
    g: &mut OMatrix<T, N, N>,
    scratch: &mut OMatrix<T, N, N>,
    vectors: &mut OMatrix<T, N, N>,
    delta_diagonal: T,
    delta_singular: T,
) -> Intervention<T>
where
    DefaultAllocator: Allocator<N, N>,
{
    let n = g.nrows();
    let mut raised = 0;
    for i in 0..n {
        if g[(i, i)] < delta_diagonal {
            g[(i, i)] = delta_diagonal;
            raised += 1;
        }
    }
    let floor = delta_singular * delta_singular;
    let mut kappa = T::one();
    if min_singular_squared(g, T::one(), scratch, vectors) < floor {
        // κ = 0 leaves D, whose singular values are its entries ≥ δ_D ≥ δ_G: bisection keeps `lo` feasible.
        let (mut lo, mut hi) = (T::zero(), T::one());
        for _ in 0..KAPPA_STEPS {
            let mid = (lo + hi) * T::lit(0.5);
            if min_singular_squared(g, mid, scratch, vectors) >= floor {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        kappa = lo;
        for i in 0..n {
            for j in 0..n {
                if i != j {
                    g[(i, j)] *= kappa;
                }
            }
        }
    }
    Intervention {
        raised,
        coupling_scale: kappa,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix1, Matrix2};

    fn run(sup: Supervisor<f64>, g: Matrix2<f64>) -> (Matrix2<f64>, Intervention<f64>) {
        let mut g = g;
        let report = sup.supervise(&mut g, &mut Matrix2::zeros(), &mut Matrix2::zeros());
        (g, report)
    }

    #[test]
    fn symmetric_mode_raises_wrong_sign_eigenvalues() {
        // Invertible, but its symmetric part has eigenvalue −1: clipping singular values would let it pass.
        let g = Matrix2::new(1.0, 0.0, 0.0, -1.0);
        let (out, report) = run(Supervisor::SymmetricPositiveDefinite { delta: 0.1 }, g);
        assert_eq!(report.raised, 1);
        assert!((out - Matrix2::new(1.0, 0.0, 0.0, 0.1)).norm() < 1e-14);
        let min = out.symmetric_eigen().eigenvalues.min();
        assert!(min >= 0.1 - 1e-14);
    }

    #[test]
    fn symmetric_mode_keeps_a_healthy_estimate() {
        let g = Matrix2::new(2.0, 0.3, 0.3, 1.0);
        let (out, report) = run(Supervisor::SymmetricPositiveDefinite { delta: 0.1 }, g);
        assert!(!report.intervened());
        assert_eq!(out, g);
        let mut one = Matrix1::new(-3.0);
        let r = Supervisor::SymmetricPositiveDefinite { delta: 0.5 }.supervise(
            &mut one,
            &mut Matrix1::zeros(),
            &mut Matrix1::zeros(),
        );
        assert_eq!((one[(0, 0)], r.raised), (0.5, 1));
    }

    #[test]
    fn general_mode_shrinks_coupling_to_the_margin() {
        let g = Matrix2::new(1.0, 1.0, 1.0, 1.0); // singular
        let sup = Supervisor::General {
            delta_diagonal: 0.5,
            delta_singular: 0.2,
        };
        let (out, report) = run(sup, g);
        assert!(report.coupling_scale < 1.0 && report.coupling_scale > 0.0);
        let sigma_min = out.singular_values().min();
        assert!((0.2 - 1e-12..0.2 + 1e-5).contains(&sigma_min), "{sigma_min}");
        let (out, report) = run(sup, Matrix2::new(-1.0, 0.0, 0.0, 2.0));
        assert_eq!((report.raised, out[(0, 0)]), (1, 0.5));
    }

    #[test]
    fn margins_are_validated() {
        assert_eq!(
            Supervisor::SymmetricPositiveDefinite { delta: 0.0 }.validate(),
            Err(Error::NonPositive("supervisor delta"))
        );
        assert!(matches!(
            Supervisor::General {
                delta_diagonal: 0.1,
                delta_singular: 0.2
            }
            .validate(),
            Err(Error::OutOfRange { .. })
        ));
    }
}
