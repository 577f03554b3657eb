//! Initial credits by least squares (§6.2): fit ω_ij so that Ĝ(x_k) ≈ G0(x_k | nominal parameters) at sample
//! points x_k, element by element.
//!
//! ```text
//! minimise over ω_ij:  Σ_k (a_i(x_k) · ω_ij + δ_ij − G0_ij(x_k))²
//! minimum norm:  ω = A⁺ y            (SVD pseudo-inverse; with fewer points than rules the fit is exact)
//! ridge:         ω = Aᵀ (A Aᵀ + λ I)⁻¹ y
//! ```
//!
//! `A` stacks the firing strengths `a_i(x_k)ᵀ` row by row and `y_k = G0_ij(x_k) − δ_ij`. The symmetric variant
//! fits the symmetric part `(G0_ij + G0_ji)/2` once for both credits, so ω_ij = ω_ji exactly.

use alloc::vec::Vec;

use nalgebra::{DMatrix, DVector, DefaultAllocator, Dim, DimMul, DimProd, OMatrix};

use crate::design::Design;
use crate::dims::ControllerAllocator;
use crate::error::{Error, Result, all_finite, finite, same_size};
use crate::real::Real;

/// How the least-squares problem is regularised.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fit<T> {
    /// The minimum-norm solution, through the pseudo-inverse (singular values below `tolerance · σ_max` are
    /// treated as zero).
    MinimumNorm {
        /// Relative cut-off for small singular values.
        tolerance: T,
    },
    /// Ridge regression with penalty `λ > 0` on `|ω|²`.
    Ridge {
        /// The penalty λ.
        lambda: T,
    },
}

/// The fitted credits and how well they reproduce G0.
#[derive(Clone, Debug, PartialEq)]
pub struct CreditFit<T, N, M>
where
    T: Real,
    N: DimMul<N>,
    M: Dim,
    DefaultAllocator: nalgebra::allocator::Allocator<M, DimProd<N, N>>,
{
    /// Column `i·n + j` is ω_ij, ready for [`crate::Parameters::omega`].
    pub omega: OMatrix<T, M, DimProd<N, N>>,
    /// Root mean square of `Ĝ(x_k) − G0(x_k)` over all points and entries.
    pub rms_residual: T,
    /// Largest `|Ĝ_ij(x_k) − G0_ij(x_k)|`.
    pub max_residual: T,
    /// Credits clipped to the design's bound on ω (they are fitted unconstrained).
    pub clipped: usize,
}

/// Fits the initial credits of `design` to the nominal decoupling matrix `g0` at `states`.
///
/// `states` holds one state `x_k` per point, each `n·p` long (the layout of the controller's `x`);
/// `g0` holds `G0(x_k)` per point, row-major `n × n`.
///
/// # Errors
/// [`Error::Dimension`] for lengths that do not match, [`Error::NonFinite`] for NaN or infinity,
/// [`Error::NonPositive`] for no points or a non-positive λ or tolerance, [`Error::NoConvergence`] if the SVD fails,
/// [`Error::OutOfRange`] for more than [`crate::limits::MAX_FIT_ENTRIES`] entries `points · m · n`,
/// [`Error::Overflow`] for a G0 whose fitted target or residual overflows. The fit itself is scaled, so a huge but
/// finite G0 gives clipped credits and a finite (large) residual.
pub fn fit_credits<T, N, P, K, L, M>(
    design: &Design<T, N, P, K, L, M>,
    states: &[T],
    g0: &[T],
    fit: Fit<T>,
) -> Result<CreditFit<T, N, M>>
where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    let (n, m) = (design.subsystems(), design.rules());
    let width = n * design.order();
    if states.is_empty() {
        return Err(Error::NonPositive("number of sample points"));
    }
    if !states.len().is_multiple_of(width) {
        return Err(Error::Dimension {
            name: "states (a multiple of n*p)",
            expected: (states.len() / width + 1) * width,
            found: states.len(),
        });
    }
    let points = states.len() / width;
    // The regressors are `points × m` for each subsystem: bounded before they are allocated.
    crate::limits::product("sample points * rules", &[points, m, n], crate::limits::MAX_FIT_ENTRIES)?;
    same_size("g0 (points * n * n)", points * n * n, g0.len())?;
    all_finite("states", states)?;
    all_finite("g0", g0)?;
    match fit {
        Fit::MinimumNorm { tolerance } => finite("tolerance", tolerance).and_then(|t| {
            if t > T::zero() {
                Ok(t)
            } else {
                Err(Error::NonPositive("tolerance"))
            }
        })?,
        Fit::Ridge { lambda } => crate::error::positive("lambda", lambda)?,
    };

    // A_i: firing strengths of subsystem i's rule base at every point.
    let mut regressors: Vec<DMatrix<T>> = Vec::with_capacity(n);
    let mut row = alloc::vec![T::zero(); m];
    for i in 0..n {
        let rb = design.rule_base(i).ok_or(Error::Dimension {
            name: "rule bases",
            expected: n,
            found: i,
        })?;
        let mut a = DMatrix::zeros(points, m);
        for (k, x) in states.chunks_exact(width).enumerate() {
            rb.firing_strengths(x, &mut row)?;
            for (j, &v) in row.iter().enumerate() {
                a[(k, j)] = v;
            }
        }
        regressors.push(a);
    }

    let symmetric = design.settings().symmetric;
    let target = |k: usize, i: usize, j: usize| {
        let g = |r: usize, c: usize| g0[k * n * n + r * n + c];
        // Halves first: the sum of two huge entries would overflow.
        let value = if symmetric {
            g(i, j) * T::lit(0.5) + g(j, i) * T::lit(0.5)
        } else {
            g(i, j)
        };
        if i == j { value - T::one() } else { value }
    };
    let nn = N::from_usize(n).mul(N::from_usize(n));
    let mut omega = OMatrix::<T, M, DimProd<N, N>>::zeros_generic(M::from_usize(m), nn);
    let bound = design.settings().bounds.credits;
    let mut clipped = 0;
    for i in 0..n {
        let a = &regressors[i];
        for j in 0..n {
            if symmetric && j < i {
                let mirrored = omega.column(j * n + i).into_owned();
                omega.set_column(i * n + j, &mirrored);
                continue;
            }
            // The fit is linear in y: a target far from unit size is solved scaled by a power of two (exact), so
            // that a huge G0 cannot overflow the factorisation, then scaled back (credits beyond the bound are
            // clipped below).
            let y = DVector::from_fn(points, |k, _| target(k, i, j));
            let scale = power_of_two_scale(y.amax()).ok_or(Error::Overflow("g0 - I (the fitted target)"))?;
            let w = solve(a, &(y / scale), fit)?;
            if !w.iter().all(|v| v.is_finite()) {
                return Err(Error::NoConvergence("least-squares fit of the credits"));
            }
            let w = w * scale;
            for (r, &v) in w.iter().enumerate() {
                clipped += usize::from(v.abs() > bound);
                omega[(r, i * n + j)] = v.clamp(-bound, bound);
            }
        }
    }

    // The residuals, then their RMS scaled by the largest, so that neither overflows for a huge G0.
    let mut residuals = DVector::zeros(points * n * n);
    for i in 0..n {
        for j in 0..n {
            let credits = DVector::from_iterator(m, omega.column(i * n + j).iter().copied());
            let fitted = &regressors[i] * credits;
            for k in 0..points {
                let delta = if i == j { T::one() } else { T::zero() };
                residuals[k * n * n + i * n + j] = fitted[k] + delta - g0[k * n * n + i * n + j];
            }
        }
    }
    let worst = residuals.amax();
    if !worst.is_finite() {
        return Err(Error::Overflow("residual G^ - G0 of the fit"));
    }
    let count = T::lit((points * n * n) as f64);
    let sum = residuals.iter().fold(T::zero(), |acc, &r| acc + r * r);
    let rms = if sum.is_finite() {
        (sum / count).sqrt()
    } else {
        // The squares overflow: the same RMS, scaled by the largest residual.
        let sum = residuals
            .iter()
            .fold(T::zero(), |acc, &r| acc + (r / worst) * (r / worst));
        worst * (sum / count).sqrt()
    };
    Ok(CreditFit {
        omega,
        rms_residual: rms,
        max_residual: worst,
        clipped,
    })
}

/// 1 for a target of ordinary size (so that ordinary fits are unchanged bit for bit), else the power of two
/// nearest its size; `None` for a non-finite size.
fn power_of_two_scale<T: Real>(size: T) -> Option<T> {
    if !size.is_finite() {
        return None;
    }
    let edge = T::max_value().unwrap_or_else(T::one).sqrt();
    if size > edge || (size > T::zero() && size < edge.recip()) {
        Some(T::lit(2.0).powf(size.log2().floor()))
    } else {
        Some(T::one())
    }
}

/// The QR sweeps the least-squares SVD may take before it reports [`Error::NoConvergence`].
const SVD_ITERATIONS: usize = 10_000;

fn solve<T: Real>(a: &DMatrix<T>, y: &DVector<T>, fit: Fit<T>) -> Result<DVector<T>> {
    match fit {
        Fit::MinimumNorm { tolerance } => {
            // Bounded: nalgebra's `svd` iterates until it converges, which a pathological matrix may never do.
            // Its tolerance, 5 ε, keeps every fit that converges bit for bit.
            let svd = a
                .clone()
                .try_svd(true, true, T::default_epsilon() * T::lit(5.0), SVD_ITERATIONS)
                .ok_or(Error::NoConvergence("least-squares SVD"))?;
            let cutoff = tolerance * svd.singular_values.max();
            svd.solve(y, cutoff)
                .map_err(|_| Error::NoConvergence("least-squares SVD"))
        }
        Fit::Ridge { lambda } => {
            let mut gram = a * a.transpose();
            for k in 0..gram.nrows() {
                gram[(k, k)] += lambda;
            }
            let z = gram.cholesky().ok_or(Error::Singular("A A^T + lambda I"))?.solve(y);
            Ok(a.transpose() * z)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Bounds, Gains, GridRuleBase, Membership, Projection, Settings, Shape, Supervisor};
    use nalgebra::{DMatrix, DVector, Dyn};

    fn design(symmetric: bool) -> Design<f64, Dyn, Dyn, Dyn, Dyn, Dyn> {
        let labels: Vec<_> = (0..4)
            .map(|k| Membership::gaussian(-1.5 + k as f64, 0.8).unwrap())
            .collect();
        let rb = GridRuleBase::new(&[0, 2], &[&labels, &labels]).unwrap();
        Design::new(
            DVector::from_element(2, rb),
            Shape::TypeIII { b: 2.0 },
            DMatrix::from_element(2, 2, 5.0),
            DVector::from_element(2, DMatrix::identity(2, 2)),
            Gains {
                centres: DVector::from_element(2, 1.0),
                spreads: DVector::from_element(2, 1.0),
                credits: DMatrix::from_element(2, 2, 1.0),
            },
            Settings {
                bounds: Bounds {
                    centres: 10.0,
                    spreads: 1.0,
                    credits: 5.0,
                    boundary_layer: 0.05,
                },
                deadzone: 0.0,
                supervisor: Supervisor::SymmetricPositiveDefinite { delta: 0.1 },
                projection: Projection::Componentwise,
                symmetric,
                adapt_spreads: false,
            },
        )
        .unwrap()
    }

    fn g0(x: &[f64]) -> [f64; 4] {
        let c = x[2].cos();
        [1.2 + 0.3 * c, 0.2 * c, 0.2 * c, 0.9]
    }

    #[test]
    fn fewer_points_than_rules_fit_exactly_with_minimum_norm() {
        let d = design(true);
        let states: Vec<f64> = (0..8)
            .flat_map(|k| {
                let t = k as f64 * 0.7;
                [t.sin(), 0.0, (1.3 * t).cos(), 0.0]
            })
            .collect();
        let g: Vec<f64> = states.chunks(4).flat_map(g0).collect();
        let fit = fit_credits(&d, &states, &g, Fit::MinimumNorm { tolerance: 1e-12 }).unwrap();
        assert!(fit.max_residual < 1e-9, "{}", fit.max_residual);
        assert_eq!(fit.omega.column(1), fit.omega.column(2));
    }

    #[test]
    fn ridge_trades_residual_for_norm() {
        let d = design(false);
        let states: Vec<f64> = (0..40)
            .flat_map(|k| [(k as f64 * 0.37).sin() * 2.0, 0.0, k as f64 * 0.1 - 2.0, 0.0])
            .collect();
        let g: Vec<f64> = states.chunks(4).flat_map(g0).collect();
        let exact = fit_credits(&d, &states, &g, Fit::MinimumNorm { tolerance: 1e-12 }).unwrap();
        let ridge = fit_credits(&d, &states, &g, Fit::Ridge { lambda: 1.0 }).unwrap();
        assert!(ridge.rms_residual >= exact.rms_residual);
        assert!(ridge.omega.norm() <= exact.omega.norm());
        assert_eq!(
            fit_credits(&d, &states[..3], &g, Fit::Ridge { lambda: 1.0 }).err(),
            Some(Error::Dimension {
                name: "states (a multiple of n*p)",
                expected: 4,
                found: 3
            })
        );
        assert_eq!(
            fit_credits(&d, &states, &g, Fit::Ridge { lambda: 0.0 }).err(),
            Some(Error::NonPositive("lambda"))
        );
    }
}
