//! The Riccati design (35): the weight `P` of the Lyapunov function `V = ½ eᵀP e` and of the adaptation error
//! `σ = bᵀP e` (34), docs/design.md §4.
//!
//! ```text
//! Aᵀ P + P A + ρ⁻² P b bᵀ P + Q = 0                                       (35)
//! ```
//!
//! `A` is the companion matrix of the error dynamics (24), `b = (0, …, 0, 1)`, `Q = Qᵀ > 0` and ρ > 0 the
//! attenuation level. A real solution exists only for `ρ ≥ γ* = ‖Q^½ (sI − A)⁻¹ b‖∞` (the paper's ρ = 0.02 and
//! ρ = 0.01 are below it). For every ρ > γ* there are two positive definite solutions; [`solve`] returns the
//! *stabilising* one, the one for which `A + ρ⁻² b bᵀ P` is Hurwitz. The other one is much larger and weights the
//! velocity error almost alone (`bᵀP ≈ (0.05, 32)` for the robot), so adaptation drives only that error to zero.
//!
//! Method: Newton–Kleinman from `P₀ = 0`, each step a Lyapunov equation solved by the Cayley transform and squared
//! Smith iteration (no Kronecker products, no allocation for `Const` sizes). From `P₀ = 0` with `A` Hurwitz the
//! iterates increase monotonically to the stabilising solution whenever ρ > γ*.
//!
//! ```
//! use nalgebra::{Const, Matrix2, Vector2};
//! use nfcore::{Error, riccati};
//!
//! // The pendulum's error dynamics, α = (10, 100), with Q = 10 I.
//! let a = riccati::companion(&Vector2::new(10.0_f64, 100.0))?;
//! let b = riccati::input_vector(Const::<2>);
//! let q = Matrix2::identity() * 10.0;
//! assert!((riccati::gamma_star(&a, &b, &q)? - 0.3162).abs() < 1e-4);
//! let design = riccati::solve(&a, &b, &q, 0.5)?;
//! assert!((design.p[(0, 0)] - 56.78).abs() < 5e-3 && (design.p[(1, 1)] - 0.0557).abs() < 5e-5);
//! // The paper's ρ = 0.02 is below γ*.
//! assert!(matches!(riccati::solve(&a, &b, &q, 0.02), Err(Error::Infeasible { .. })));
//! # Ok::<(), Error>(())
//! ```

use nalgebra::allocator::Allocator;
use nalgebra::{Cholesky, DefaultAllocator, Dim, DimMin, OMatrix, OVector, U1};

use crate::error::{Error, Result, all_finite, positive};
pub use crate::hinf::gamma_star;
use crate::hurwitz::check_hurwitz;
pub use crate::limits::MAX_ORDER;
use crate::limits::at_most;
use crate::lyapunov::{is_hurwitz, lyapunov, symmetric_part};
use crate::real::Real;

/// Most Newton–Kleinman steps; from `P₀ = 0` a feasible design needs 2 to about 15, more the closer ρ is to γ*.
const MAX_NEWTON_STEPS: usize = 100;
/// Newton–Kleinman steps without a new smallest residual after which the iteration has stalled at rounding level.
const STALL_STEPS: usize = 10;

/// The stabilising solution of (35) and how it was obtained.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution<T, P>
where
    T: Real,
    P: Dim,
    DefaultAllocator: Allocator<P, P>,
{
    /// The stabilising solution `P = Pᵀ > 0` (exactly symmetric).
    pub p: OMatrix<T, P, P>,
    /// The smallest feasible attenuation level γ* = ‖Q^½ (sI − A)⁻¹ b‖∞.
    pub gamma_star: T,
    /// The relative residual `‖Aᵀ P + P A + ρ⁻² P b bᵀ P + Q‖_F / ‖Q‖_F`.
    pub residual: T,
    /// The number of Newton–Kleinman steps taken.
    pub iterations: usize,
}

/// The companion matrix `A_i` of the error dynamics (24), (40), docs/design.md §4.
///
/// ```text
/// s^p + α_p s^(p−1) + … + α_2 s + α_1          (α_1 multiplies the position error)
///
///       ⎡  0     1     0    …    0  ⎤
///       ⎢  0     0     1    …    0  ⎥
/// A_i = ⎢  ⋮                ⋱    ⋮  ⎥
///       ⎢  0     0     0    …    1  ⎥
///       ⎣ −α_1  −α_2  −α_3  …  −α_p ⎦
/// ```
///
/// # Errors
/// [`Error::NonFinite`] for a NaN or infinite coefficient, [`Error::NonPositive`] for an empty `alpha`,
/// [`Error::OutOfRange`] for more than [`MAX_ORDER`] coefficients (checked before the `p × p` matrix is built).
pub fn companion<T, P>(alpha: &OVector<T, P>) -> Result<OMatrix<T, P, P>>
where
    T: Real,
    P: Dim,
    DefaultAllocator: Allocator<P, P> + Allocator<P>,
{
    all_finite("alpha", alpha.iter())?;
    if alpha.is_empty() {
        return Err(Error::NonPositive("order of `alpha`"));
    }
    at_most("order p (length of alpha)", alpha.len(), MAX_ORDER)?;
    let (order, _) = alpha.shape_generic();
    let p = order.value();
    Ok(OMatrix::from_fn_generic(order, order, |row, col| {
        if row + 1 == p {
            -alpha.get(col).copied().unwrap_or_else(T::zero)
        } else if col == row + 1 {
            T::one()
        } else {
            T::zero()
        }
    }))
}

/// The input vector `b = (0, …, 0, 1)` of the error dynamics (40), of order `order`.
///
/// For a runtime order taken from outside, use [`try_input_vector`], which checks it against [`MAX_ORDER`]
/// before allocating; this one allocates whatever `order` says.
pub fn input_vector<T, P>(order: P) -> OVector<T, P>
where
    T: Real,
    P: Dim,
    DefaultAllocator: Allocator<P>,
{
    let p = order.value();
    OVector::from_fn_generic(order, U1, |row, _| if row + 1 == p { T::one() } else { T::zero() })
}

/// [`input_vector`] for an order checked first: `1 ≤ order ≤ MAX_ORDER`.
///
/// # Errors
/// [`Error::OutOfRange`] naming the order.
pub fn try_input_vector<T, P>(order: P) -> Result<OVector<T, P>>
where
    T: Real,
    P: Dim,
    DefaultAllocator: Allocator<P>,
{
    at_most("order p", order.value(), MAX_ORDER)?;
    Ok(input_vector(order))
}

/// Checks a given `P` against (35) for the weight `q` and attenuation level `rho`: `P` symmetric positive definite
/// and the relative residual `‖Aᵀ P + P A + ρ⁻² P b bᵀ P + Q‖_F / ‖Q‖_F` at most `√ε` (what [`solve`] accepts).
/// Returns the residual.
///
/// # Errors
/// The errors of [`gamma_star`]'s checks of `a`, `b`, `q`; [`Error::NonPositive`] or [`Error::NonFinite`] for
/// `rho` and `p`; [`Error::Inconsistent`] for a `p` that is not symmetric or not positive definite;
/// [`Error::Residual`] (subsystem 0) with the residual when `p` does not solve (35).
pub fn check_solution<T, P>(
    a: &OMatrix<T, P, P>,
    b: &OVector<T, P>,
    q: &OMatrix<T, P, P>,
    rho: T,
    p: &OMatrix<T, P, P>,
) -> Result<T>
where
    T: Real,
    P: Dim,
    DefaultAllocator: Allocator<P, P> + Allocator<P>,
{
    crate::hinf::check_design(a, b, q)?;
    positive("rho", rho)?;
    all_finite("riccati P", p.iter())?;
    if p.nrows() != a.nrows() || p.ncols() != a.nrows() {
        return Err(Error::Dimension {
            name: "riccati P (order p)",
            expected: a.nrows(),
            found: p.nrows().max(p.ncols()),
        });
    }
    if (p - p.transpose()).amax() > T::lit(1e-9) * p.amax() {
        return Err(Error::Inconsistent("each Riccati solution P_i must be symmetric"));
    }
    if Cholesky::new(symmetric_part(p)).is_none() {
        return Err(Error::Inconsistent(
            "each Riccati solution P_i must be positive definite",
        ));
    }
    let q = symmetric_part(q);
    let residual = riccati_residual(a, b, &q, &symmetric_part(p), (rho * rho).recip()).norm() / q.norm();
    let tolerance = T::default_epsilon().sqrt();
    if residual <= tolerance {
        Ok(residual)
    } else {
        Err(Error::Residual {
            name: "riccati P of (35)",
            subsystem: 0,
            residual: residual.to_f64(),
            tolerance: tolerance.to_f64(),
        })
    }
}

/// [`check_solution`] for every subsystem: column `i` of `alpha` is α_i of (24), checked Hurwitz first (named
/// `alpha`), and `riccati[i]` its `P_i`, with one `Q` and one ρ for all.
///
/// # Errors
/// The first failing subsystem's error, with its index: [`Error::NotHurwitzRoot`], [`Error::Residual`], or the
/// errors of [`check_solution`].
pub fn check_subsystem_solutions<T, P, N>(
    alpha: &OMatrix<T, P, N>,
    q: &OMatrix<T, P, P>,
    rho: T,
    riccati: &OVector<OMatrix<T, P, P>, N>,
) -> Result<()>
where
    T: Real,
    P: Dim,
    N: Dim,
    DefaultAllocator: Allocator<P, P> + Allocator<P> + Allocator<P, N> + Allocator<N>,
{
    check_subsystem_solutions_with_weights(alpha, |_| q, rho, riccati)
}

/// [`check_subsystem_solutions`] with a weight of its own for each subsystem: `weight(i)` is `Q_i`.
///
/// # Errors
/// As [`check_subsystem_solutions`].
pub fn check_subsystem_solutions_with_weights<'q, T, P, N>(
    alpha: &OMatrix<T, P, N>,
    weight: impl Fn(usize) -> &'q OMatrix<T, P, P>,
    rho: T,
    riccati: &OVector<OMatrix<T, P, P>, N>,
) -> Result<()>
where
    T: Real,
    P: Dim,
    N: Dim,
    DefaultAllocator: Allocator<P, P> + Allocator<P> + Allocator<P, N> + Allocator<N>,
    OMatrix<T, P, P>: 'q,
{
    let (order, _) = alpha.shape_generic();
    crate::error::same_size("riccati (subsystems)", alpha.ncols(), riccati.len())?;
    let b = try_input_vector(order)?;
    for (i, (column, p)) in alpha.column_iter().zip(riccati.iter()).enumerate() {
        let column = column.into_owned();
        check_hurwitz(&column, i)?;
        check_solution(&companion(&column)?, &b, weight(i), rho, p).map_err(|error| match error {
            Error::Residual {
                name,
                residual,
                tolerance,
                ..
            } => Error::Residual {
                name,
                subsystem: i,
                residual,
                tolerance,
            },
            other => other,
        })?;
    }
    Ok(())
}

/// The stabilising solution of the Riccati equation (35) for the attenuation level `rho`.
///
/// ```text
/// Aᵀ P + P A + ρ⁻² P b bᵀ P + Q = 0,     A + ρ⁻² b bᵀ P Hurwitz,     P = Pᵀ > 0
/// ```
///
/// Newton–Kleinman from `P₀ = 0`: with `F_k = A + ρ⁻² b bᵀ P_k` and the residual `R(P_k)` of (35), each step
/// solves the Lyapunov equation `F_kᵀ H + H F_k + R(P_k) = 0` and sets `P_{k+1} = P_k + H` (the correction form of
/// `F_kᵀ P_{k+1} + P_{k+1} F_k = −Q + ρ⁻² P_k b bᵀ P_k`). Every `F_k` is Hurwitz and `P_k` increases to the
/// stabilising solution when ρ > γ*; the step stops once the relative residual reaches rounding level.
///
/// # Errors
/// [`Error::NonPositive`] or [`Error::NonFinite`] for `rho`; the errors of [`gamma_star`]; [`Error::Infeasible`]
/// (with γ*) when ρ ≤ γ*, or when a closed loop `F_k` is not Hurwitz or the iteration runs out of steps (for ρ
/// above the computed γ*, a design at or beyond the true limit); [`Error::NoConvergence`] when the residual stalls
/// above `√ε` (an ill-conditioned design for this precision: solve it in `f64` and convert `P`) or `P` is not
/// positive definite.
pub fn solve<T, P>(a: &OMatrix<T, P, P>, b: &OVector<T, P>, q: &OMatrix<T, P, P>, rho: T) -> Result<Solution<T, P>>
where
    T: Real,
    P: DimMin<P, Output = P>,
    DefaultAllocator: Allocator<P, P> + Allocator<P>,
{
    positive("rho", rho)?;
    let gamma_star = gamma_star(a, b, q)?;
    let infeasible = Error::Infeasible {
        rho: rho.to_f64(),
        gamma_star: gamma_star.to_f64(),
    };
    if rho <= gamma_star {
        return Err(infeasible);
    }
    let q = symmetric_part(q);
    let gain = (rho * rho).recip();
    let q_norm = q.norm();
    let target = T::default_epsilon() * T::lit(100.0);
    let accept = T::default_epsilon().sqrt();

    // P₀ = 0, R(P₀) = Q.
    let (order, _) = a.shape_generic();
    let mut p = OMatrix::zeros_generic(order, order);
    let mut residual = q.clone();
    let mut relative = T::one();
    let mut best = (p.clone(), relative);
    let mut iterations = 0;
    let mut since_best = 0;
    while iterations < MAX_NEWTON_STEPS && since_best < STALL_STEPS {
        iterations += 1;
        let closed_loop = closed_loop(a, b, &p, gain);
        let step = lyapunov(&closed_loop, &residual).ok_or(infeasible)?;
        p = symmetric_part(&(p + step));
        residual = riccati_residual(a, b, &q, &p, gain);
        let previous = relative;
        relative = residual.norm() / q_norm;
        if !relative.is_finite() {
            return Err(infeasible);
        }
        since_best += 1;
        if relative < best.1 {
            best = (p.clone(), relative);
            since_best = 0;
        }
        // Rounding level, or a stall near it: Newton would at least halve the residual.
        if relative <= target || (relative <= accept && relative > previous * T::lit(0.5)) {
            break;
        }
    }
    let (p, relative) = best;
    if relative > accept {
        // A stall with every closed loop stable is rounding; running out of steps means P keeps growing or
        // converges linearly, the signs of ρ at or below the true γ*.
        return Err(if since_best >= STALL_STEPS {
            Error::NoConvergence("Riccati design (35): the residual stalls above √ε in this precision")
        } else {
            infeasible
        });
    }
    if !is_hurwitz(&closed_loop(a, b, &p, gain)) {
        return Err(infeasible);
    }
    if Cholesky::new(p.clone()).is_none() {
        return Err(Error::NoConvergence("Riccati design (35): P is not positive definite"));
    }
    Ok(Solution {
        p,
        gamma_star,
        residual: relative,
        iterations,
    })
}

/// The closed loop `A + ρ⁻² b bᵀ P` of (35).
fn closed_loop<T, P>(a: &OMatrix<T, P, P>, b: &OVector<T, P>, p: &OMatrix<T, P, P>, gain: T) -> OMatrix<T, P, P>
where
    T: Real,
    P: Dim,
    DefaultAllocator: Allocator<P, P> + Allocator<P>,
{
    let mut f = a.clone();
    f.ger(gain, b, &(p * b), T::one());
    f
}

/// The residual `Aᵀ P + P A + ρ⁻² (P b)(P b)ᵀ + Q` of (35), for a symmetric `P`.
fn riccati_residual<T, P>(
    a: &OMatrix<T, P, P>,
    b: &OVector<T, P>,
    q: &OMatrix<T, P, P>,
    p: &OMatrix<T, P, P>,
    gain: T,
) -> OMatrix<T, P, P>
where
    T: Real,
    P: Dim,
    DefaultAllocator: Allocator<P, P> + Allocator<P>,
{
    let pa = p * a;
    let pb = p * b;
    let mut residual = pa.transpose() + pa + q;
    residual.ger(gain, &pb, &pb, T::one());
    residual
}

/// The stabilising `P_i` of every subsystem: column `i` of `alpha` is α_i of (24), `A_i` its [`companion`]
/// matrix, with one `Q` and one ρ for all (as in §7).
///
/// # Errors
/// [`Error::NotHurwitzRoot`] naming `alpha`, the subsystem and the root for unstable error dynamics; the errors
/// of [`companion`] and [`solve`] (the first failing subsystem's).
pub fn subsystem_solutions<T, P, N>(
    alpha: &OMatrix<T, P, N>,
    q: &OMatrix<T, P, P>,
    rho: T,
) -> Result<OVector<OMatrix<T, P, P>, N>>
where
    T: Real,
    P: DimMin<P, Output = P>,
    N: Dim,
    DefaultAllocator: Allocator<P, P> + Allocator<P> + Allocator<P, N> + Allocator<N>,
{
    let (p, n) = alpha.shape_generic();
    let b = try_input_vector(p)?;
    for (i, column) in alpha.column_iter().enumerate() {
        check_hurwitz(&column.into_owned(), i)?;
    }
    let mut solutions = OVector::from_element_generic(n, U1, OMatrix::zeros_generic(p, p));
    for (solution, column) in solutions.iter_mut().zip(alpha.column_iter()) {
        *solution = solve(&companion(&column.into_owned())?, &b, q, rho)?.p;
    }
    Ok(solutions)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Complex, Const, DMatrix, DVector, Dyn, Matrix2, Vector2};
    use proptest::prelude::*;

    /// The paper's error dynamics: pendulum α = (10, 100), robot α = (100, 65), both with Q = 10 I.
    const PENDULUM: [f64; 2] = [10.0, 100.0];
    const ROBOT: [f64; 2] = [100.0, 65.0];

    fn design<T: Real>(alpha: [f64; 2]) -> (Matrix2<T>, Vector2<T>, Matrix2<T>) {
        let alpha = Vector2::new(T::lit(alpha[0]), T::lit(alpha[1]));
        let a = companion(&alpha).expect("finite alpha");
        (a, input_vector(Const::<2>), Matrix2::identity() * T::lit(10.0))
    }

    fn relative_error(found: f64, expected: f64) -> f64 {
        (found - expected).abs() / expected.abs()
    }

    /// The eigenvalues by nalgebra's Schur form, `None` where its QR iteration has not converged after 10 000
    /// steps: unbounded (`complex_eigenvalues`) it cycles for ever on some random matrices.
    fn eigenvalues(m: &DMatrix<f64>) -> Option<DVector<Complex<f64>>> {
        nalgebra::Schur::try_new(m.clone(), f64::EPSILON, 10_000).map(|schur| schur.complex_eigenvalues())
    }

    /// The eigenvalues' largest real part (independent of the Lyapunov test), `None` as [`eigenvalues`].
    fn spectral_abscissa(m: &DMatrix<f64>) -> Option<f64> {
        Some(eigenvalues(m)?.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max))
    }

    /// `(jωI − A)⁻¹ b` of a companion matrix is `(1, s, …, s^(p−1)) / d(s)`: the weighted gain without any
    /// matrix solve.
    fn companion_gain(alpha: &[f64], q: &DMatrix<f64>, w: f64) -> f64 {
        let s = Complex::new(0.0, w);
        let mut d = Complex::new(1.0, 0.0);
        for &coefficient in alpha.iter().rev() {
            d = d * s + coefficient;
        }
        let mut v = [Complex::new(0.0, 0.0); 4];
        let mut power = Complex::new(1.0, 0.0);
        for entry in v.iter_mut().take(alpha.len()) {
            *entry = power / d;
            power *= s;
        }
        let mut value = 0.0;
        for (i, vi) in v.iter().enumerate().take(alpha.len()) {
            for (j, vj) in v.iter().enumerate().take(alpha.len()) {
                value += (vi.conj() * vj).re * q[(i, j)];
            }
        }
        value
    }

    /// γ* by brute force: the companion gain on `steps + 1` frequencies from 10⁻³ to 10⁴, and ω = 0.
    fn brute_force_gamma_star(alpha: &[f64], q: &DMatrix<f64>, steps: u32) -> f64 {
        (0..=steps)
            .map(|k| 10f64.powf(-3.0 + 7.0 * f64::from(k) / f64::from(steps)))
            .chain([0.0])
            .map(|w| companion_gain(alpha, q, w))
            .fold(0.0, f64::max)
            .sqrt()
    }

    #[test]
    fn companion_matrix_and_input_vector() {
        let a = companion(&DVector::from_vec(vec![1.0, 2.0, 3.0])).expect("finite");
        let expected = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, 0.0, 0.0, 1.0, -1.0, -2.0, -3.0]);
        assert_eq!(a, expected);
        assert_eq!(input_vector::<f64, _>(Dyn(3)), DVector::from_vec(vec![0.0, 0.0, 1.0]));
        assert_eq!(companion(&Vector2::new(1.0, f64::NAN)), Err(Error::NonFinite("alpha")));
    }

    #[test]
    fn gamma_star_of_the_paper_designs() {
        let (a, b, q) = design::<f64>(PENDULUM);
        let pendulum = gamma_star(&a, &b, &q).expect("pendulum design");
        // The peak is at ω = 0: √10 / α_1.
        assert!(relative_error(pendulum, 10f64.sqrt() / 10.0) < 1e-12, "{pendulum}");
        assert!((pendulum - 0.3162).abs() < 5e-5);
        let (a, b, q) = design::<f64>(ROBOT);
        let robot = gamma_star(&a, &b, &q).expect("robot design");
        assert!((robot - 0.0489).abs() < 5e-5, "{robot}");
        // Peak at ω ≈ 8.735 rad/s; reference value from a 400 001-point sweep.
        assert!(relative_error(robot, 0.048_925_592_678_025) < 1e-9, "{robot}");
    }

    #[test]
    fn gamma_star_matches_a_brute_force_sweep() {
        let q = DMatrix::identity(2, 2) * 10.0;
        for alpha in [PENDULUM, ROBOT, [4.0, 0.4], [1.0, 0.05]] {
            let (a, b, _) = design::<f64>(alpha);
            let found = gamma_star(&a, &b, &Matrix2::identity().scale(10.0)).expect("stable design");
            let expected = brute_force_gamma_star(&alpha, &q, 200_000);
            // The refined peak is at least the grid's best and within the grid's resolution of it.
            assert!(found >= expected * (1.0 - 1e-12), "{alpha:?}: {found} < {expected}");
            assert!(
                relative_error(found, expected) < 1e-5,
                "{alpha:?}: {found} vs {expected}"
            );
        }
    }

    #[test]
    fn gamma_star_finds_sharp_resonances() {
        // Damping ratios 10⁻³ and 10⁻⁴: peaks far narrower than the sweep's step. For s² + α₂ s + 1 and Q = 10 I
        // the gain 10 (1 + x) / ((1 − x)² + α₂² x), x = ω², peaks at x = √(4 − α₂²) − 1.
        for alpha in [[1.0_f64, 0.002], [1.0, 0.0002]] {
            let x = (4.0 - alpha[1] * alpha[1]).sqrt() - 1.0;
            let expected = (10.0 * (1.0 + x) / ((1.0 - x).powi(2) + alpha[1] * alpha[1] * x)).sqrt();
            let (a, b, q) = design::<f64>(alpha);
            let found = gamma_star(&a, &b, &q).expect("stable");
            assert!(
                relative_error(found, expected) < 1e-9,
                "{alpha:?}: {found} vs {expected}"
            );
            let solution = solve(&a, &b, &q, found * 1.01).expect("feasible just above γ*");
            assert!(solution.residual < 1e-9);
        }
    }

    #[test]
    fn paper_designs_with_rho_one_half() {
        // docs/design.md §4; numbers also from scipy's solve_continuous_are with r = −ρ².
        let cases = [
            (
                PENDULUM,
                [56.782_260_777_658_69, 0.563_508_326_896_295, 0.055_697_126_667_343],
            ),
            (
                ROBOT,
                [11.025_635_116_607_1, 0.050_050_100_250_702, 0.077_879_701_477_773],
            ),
        ];
        for (alpha, [p11, p12, p22]) in cases {
            let (a, b, q) = design::<f64>(alpha);
            let solution = solve(&a, &b, &q, 0.5).expect("ρ = 0.5 is feasible");
            let p = &solution.p;
            for (found, expected) in [(p[(0, 0)], p11), (p[(0, 1)], p12), (p[(1, 0)], p12), (p[(1, 1)], p22)] {
                assert!(
                    relative_error(found, expected) < 1e-9,
                    "{alpha:?}: {found} vs {expected}"
                );
            }
            assert!(solution.residual < 1e-12, "{}", solution.residual);
            assert_eq!(p, &p.transpose());
            assert!(solution.iterations >= 2 && solution.iterations < MAX_NEWTON_STEPS);
        }
        // The digits printed in docs/design.md §4, to half a unit of the last one.
        let printed = [
            (PENDULUM, [(56.78, 0.005), (0.5635, 0.000_05), (0.0557, 0.000_05)]),
            (ROBOT, [(11.03, 0.005), (0.0501, 0.000_05), (0.0779, 0.000_05)]),
        ];
        for (alpha, digits) in printed {
            let (a, b, q) = design::<f64>(alpha);
            let p = solve(&a, &b, &q, 0.5).expect("feasible").p;
            for (found, (expected, half_unit)) in [p[(0, 0)], p[(0, 1)], p[(1, 1)]].into_iter().zip(digits) {
                assert!(
                    (found - expected).abs() <= half_unit,
                    "{alpha:?}: {found} vs {expected}"
                );
            }
        }
    }

    #[test]
    fn returns_the_stabilising_solution_not_the_other_one() {
        // The second positive definite solution of (35) at ρ = 0.5 (scipy, from the Hamiltonian's unstable
        // invariant subspace): bᵀP ≈ (0.05, 49.9) for the pendulum, (0.05, 32.4) for the robot.
        let others = [
            (
                PENDULUM,
                Matrix2::new(
                    443.217_739_222_319_2,
                    0.563_508_326_896,
                    0.563_508_326_896,
                    49.944_302_873_332_64,
                ),
            ),
            (
                ROBOT,
                Matrix2::new(
                    3_238.974_364_883_406_5,
                    0.050_050_100_25,
                    0.050_050_100_25,
                    32.422_120_298_522_34,
                ),
            ),
        ];
        let gain = 4.0;
        for (alpha, other) in others {
            let (a, b, q) = design::<f64>(alpha);
            // The other matrix really solves (35) and is positive definite, but its closed loop is unstable.
            let residual = riccati_residual(&a, &b, &q, &other, gain).norm() / q.norm();
            assert!(residual < 1e-7, "{alpha:?}: {residual}");
            assert!(Cholesky::new(other).is_some());
            let unstable = closed_loop(&a, &b, &other, gain);
            assert!(
                spectral_abscissa(&DMatrix::from_iterator(2, 2, unstable.iter().copied())).is_some_and(|s| s > 0.0)
            );
            assert!(!is_hurwitz(&unstable));

            let p = solve(&a, &b, &q, 0.5).expect("feasible").p;
            assert!((p - other).norm() > 10.0);
            let stable = closed_loop(&a, &b, &p, gain);
            assert!(spectral_abscissa(&DMatrix::from_iterator(2, 2, stable.iter().copied())).is_some_and(|s| s < 0.0));
            assert!(is_hurwitz(&stable));
        }
    }

    #[test]
    fn paper_rho_values_are_infeasible() {
        let (a, b, q) = design::<f64>(PENDULUM);
        match solve(&a, &b, &q, 0.02) {
            Err(Error::Infeasible { rho, gamma_star }) => {
                assert_eq!(rho, 0.02);
                assert!((gamma_star - 0.316).abs() < 5e-4, "{gamma_star}");
            }
            other => panic!("ρ = 0.02 accepted for the pendulum: {other:?}"),
        }
        let (a, b, q) = design::<f64>(ROBOT);
        match solve(&a, &b, &q, 0.01) {
            Err(Error::Infeasible { gamma_star, .. }) => assert!((gamma_star - 0.0489).abs() < 5e-5),
            other => panic!("ρ = 0.01 accepted for the robot: {other:?}"),
        }
        // Just below and just above the limit.
        let limit = gamma_star(&a, &b, &q).expect("stable");
        assert!(matches!(
            solve(&a, &b, &q, limit * 0.999),
            Err(Error::Infeasible { .. })
        ));
        let near = solve(&a, &b, &q, limit * 1.01).expect("feasible just above γ*");
        assert!(near.residual < 1e-9, "{}", near.residual);
    }

    #[test]
    fn bad_inputs_are_named() {
        let (a, b, q) = design::<f64>(PENDULUM);
        assert_eq!(solve(&a, &b, &q, 0.0).map(|_| ()), Err(Error::NonPositive("rho")));
        assert_eq!(solve(&a, &b, &q, -1.0).map(|_| ()), Err(Error::NonPositive("rho")));
        assert_eq!(solve(&a, &b, &q, f64::NAN).map(|_| ()), Err(Error::NonFinite("rho")));
        assert_eq!(
            solve(&a, &b, &q, f64::INFINITY).map(|_| ()),
            Err(Error::NonFinite("rho"))
        );
        let mut bad = a;
        bad[(1, 0)] = f64::INFINITY;
        assert_eq!(gamma_star(&bad, &b, &q), Err(Error::NonFinite("a")));
        assert_eq!(gamma_star(&a, &(b * f64::NAN), &q), Err(Error::NonFinite("b")));
        assert_eq!(gamma_star(&a, &b, &(q * f64::NAN)), Err(Error::NonFinite("q")));
        let asymmetric = Matrix2::new(10.0, 1.0, 0.0, 10.0);
        assert!(matches!(solve(&a, &b, &asymmetric, 0.5), Err(Error::Inconsistent(_))));
        let indefinite = Matrix2::new(10.0, 0.0, 0.0, -1.0);
        assert!(matches!(solve(&a, &b, &indefinite, 0.5), Err(Error::NonPositive(_))));
        let semidefinite = Matrix2::new(1.0, 1.0, 1.0, 1.0);
        assert!(matches!(solve(&a, &b, &semidefinite, 0.5), Err(Error::NonPositive(_))));
        // A with a zero, an unstable and an imaginary-axis pole.
        for alpha in [[0.0, 1.0], [-1.0, 1.0], [1.0, -0.5], [4.0, 0.0]] {
            let (a, b, q) = design::<f64>(alpha);
            assert_eq!(gamma_star(&a, &b, &q), Err(Error::NotHurwitz("a")), "{alpha:?}");
            assert_eq!(
                solve(&a, &b, &q, 10.0).map(|_| ()),
                Err(Error::NotHurwitz("a")),
                "{alpha:?}"
            );
        }
    }

    #[test]
    fn without_input_the_design_is_the_lyapunov_equation() {
        // b = 0: γ* = 0, every ρ is feasible and (35) is Aᵀ P + P A + Q = 0, for A = −I simply P = Q / 2.
        let a = -Matrix2::<f64>::identity();
        let q = Matrix2::new(4.0, 1.0, 1.0, 2.0);
        let solution = solve(&a, &Vector2::zeros(), &q, 1e-3).expect("feasible");
        assert_eq!(solution.gamma_star, 0.0);
        assert!((solution.p - q / 2.0).norm() < 1e-13);
    }

    #[test]
    fn f32_agrees_with_f64() {
        for alpha in [PENDULUM, ROBOT] {
            let (a, b, q) = design::<f64>(alpha);
            let reference = solve(&a, &b, &q, 0.5).expect("feasible");
            let (a, b, q) = design::<f32>(alpha);
            let single = solve(&a, &b, &q, 0.5).expect("feasible in f32");
            assert!(single.residual < 1e-4, "{alpha:?}: {}", single.residual);
            assert!(relative_error(f64::from(single.gamma_star), reference.gamma_star) < 1e-5);
            for (found, expected) in single.p.iter().zip(reference.p.iter()) {
                assert!(
                    relative_error(f64::from(*found), *expected) < 1e-4,
                    "{alpha:?}: {found} vs {expected}"
                );
            }
            assert!(matches!(solve(&a, &b, &q, 0.01), Err(Error::Infeasible { .. })));
        }
    }

    #[test]
    fn const_and_dyn_sizes_agree() {
        let alpha = [3.0, 5.0, 4.0];
        let q = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]];
        let fixed = {
            let a = companion(&nalgebra::Vector3::from(alpha)).expect("finite");
            let q = nalgebra::Matrix3::from_fn(|i, j| q[i][j]);
            solve(&a, &input_vector(Const::<3>), &q, 2.0).expect("feasible")
        };
        let dynamic = {
            let a = companion(&DVector::from_row_slice(&alpha)).expect("finite");
            let q = DMatrix::from_fn(3, 3, |i, j| q[i][j]);
            solve(&a, &input_vector(Dyn(3)), &q, 2.0).expect("feasible")
        };
        assert_eq!(fixed.iterations, dynamic.iterations);
        assert!(relative_error(fixed.gamma_star, dynamic.gamma_star) < 1e-14);
        for (x, y) in fixed.p.iter().zip(dynamic.p.iter()) {
            assert!((x - y).abs() <= 1e-12 * x.abs().max(1.0), "{x} vs {y}");
        }
        assert!(fixed.residual < 1e-9);
    }

    /// A case whose independent check did not converge is rejected (drawn again), not failed.
    fn converged<T>(value: Option<T>) -> core::result::Result<T, TestCaseError> {
        value.ok_or_else(|| TestCaseError::reject("the Schur iteration did not converge"))
    }

    /// Whether the Hamiltonian of (35) has an eigenvalue on the imaginary axis, which happens exactly for
    /// ρ < γ* (A Hurwitz): an independent check of γ*. `None` as [`eigenvalues`].
    fn hamiltonian_has_imaginary_eigenvalue(
        a: &DMatrix<f64>,
        b: &DVector<f64>,
        q: &DMatrix<f64>,
        rho: f64,
    ) -> Option<bool> {
        let p = a.nrows();
        let mut h = DMatrix::zeros(2 * p, 2 * p);
        h.view_mut((0, 0), (p, p)).copy_from(a);
        h.view_mut((0, p), (p, p)).copy_from(&(b * b.transpose() / (rho * rho)));
        h.view_mut((p, 0), (p, p)).copy_from(&(-q));
        h.view_mut((p, p), (p, p)).copy_from(&(-a.transpose()));
        let scale = h.norm();
        Some(eigenvalues(&h)?.iter().any(|l| l.re.abs() < 1e-7 * scale))
    }

    /// A Hurwitz polynomial of order 1-4 from random roots `−σ` or `−σ ± jω`, as its coefficients α_1, …, α_p,
    /// constant term first. `damped`: σ in [0.5, 3] and ω ≤ 2σ (damping ratio ≥ 0.45); else σ in [0.1, 10] and
    /// ω ≤ 10 (damping ratio ≥ 0.01).
    fn hurwitz_alpha(damped: bool) -> impl Strategy<Value = Vec<f64>> {
        let roots = prop::collection::vec((0.1f64..10.0, 0.0f64..10.0, any::<bool>()), 4);
        (1usize..=4, roots).prop_map(move |(order, roots)| {
            let mut poly = vec![1.0]; // highest power first
            let mut degree = 0;
            for (sigma, omega, pair) in roots {
                if degree == order {
                    break;
                }
                let (sigma, omega) = if damped {
                    let sigma = 0.5 + 0.25 * sigma;
                    (sigma, omega.min(2.0 * sigma))
                } else {
                    (sigma, omega)
                };
                let factor = if pair && degree + 2 <= order {
                    vec![1.0, 2.0 * sigma, sigma * sigma + omega * omega]
                } else {
                    vec![1.0, sigma]
                };
                degree += factor.len() - 1;
                let mut product = vec![0.0; poly.len() + factor.len() - 1];
                for (i, x) in poly.iter().enumerate() {
                    for (j, y) in factor.iter().enumerate() {
                        product[i + j] += x * y;
                    }
                }
                poly = product;
            }
            poly.iter().skip(1).rev().copied().collect()
        })
    }

    /// A random symmetric positive definite matrix `L Lᵀ + 0.1 I` of order `p`.
    fn spd(p: usize, entries: &[f64]) -> DMatrix<f64> {
        let l = DMatrix::from_fn(p, p, |i, j| entries[i * 4 + j]);
        &l * l.transpose() + DMatrix::identity(p, p) * 0.1
    }

    proptest! {
        #[test]
        fn random_companion_designs(
            alpha in hurwitz_alpha(false),
            entries in prop::collection::vec(-3.0f64..3.0, 16),
            factor in 1.05f64..5.0,
        ) {
            let p = alpha.len();
            let a = companion(&DVector::from_row_slice(&alpha)).expect("finite");
            let b = input_vector(Dyn(p));
            let q = spd(p, &entries);
            let limit = gamma_star(&a, &b, &q).expect("Hurwitz by construction");
            let brute = brute_force_gamma_star(&alpha, &q, 5_000);
            prop_assert!(limit >= brute * (1.0 - 1e-9), "γ* {limit} below the sweep's {brute}");
            prop_assert!(!converged(hamiltonian_has_imaginary_eigenvalue(&a, &b, &q, limit * 1.001))?);
            prop_assert!(converged(hamiltonian_has_imaginary_eigenvalue(&a, &b, &q, limit * 0.999))?);

            let solution = solve(&a, &b, &q, limit * factor).expect("feasible");
            prop_assert!(solution.residual < 1e-9, "residual {}", solution.residual);
            let direct = riccati_residual(&a, &b, &q, &solution.p, (limit * factor).powi(-2)).norm() / q.norm();
            prop_assert!(direct < 1e-9);
            prop_assert!(Cholesky::new(solution.p.clone()).is_some());
            let stable = closed_loop(&a, &b, &solution.p, (limit * factor).powi(-2));
            prop_assert!(converged(spectral_abscissa(&stable))? < 0.0);
        }

        #[test]
        fn well_damped_companion_designs_in_f32(
            alpha in hurwitz_alpha(true),
            entries in prop::collection::vec(-3.0f64..3.0, 16),
            factor in 1.05f64..5.0,
        ) {
            let p = alpha.len();
            let q = spd(p, &entries);
            let a = companion(&DVector::from_row_slice(&alpha)).expect("finite");
            let limit = gamma_star(&a, &input_vector(Dyn(p)), &q).expect("Hurwitz");
            let reference = solve(&a, &input_vector(Dyn(p)), &q, limit * factor).expect("feasible");

            let a32 = a.map(|x| x as f32);
            let q32 = q.map(|x| x as f32);
            let b32 = input_vector::<f32, _>(Dyn(p));
            let limit32 = gamma_star(&a32, &b32, &q32).expect("Hurwitz in f32");
            prop_assert!(relative_error(f64::from(limit32), limit) < 1e-3, "γ* {limit32} vs {limit}");
            let rho = (limit * factor) as f32;
            let single = solve(&a32, &b32, &q32, rho).expect("feasible in f32");
            prop_assert!(single.residual < 1e-3, "residual {}", single.residual);
            let difference = (single.p.map(f64::from) - &reference.p).norm() / reference.p.norm();
            prop_assert!(difference < 1e-2, "relative difference {difference}");
            let stable = closed_loop(&a32, &b32, &single.p, rho.powi(-2)).map(f64::from);
            prop_assert!(converged(spectral_abscissa(&stable))? < 0.0);
        }

        #[test]
        fn random_stable_systems(
            entries in prop::collection::vec(-3.0f64..3.0, 16),
            weights in prop::collection::vec(-3.0f64..3.0, 16),
            input in prop::collection::vec(-2.0f64..2.0, 4),
            p in 1usize..=4,
            margin in 0.1f64..2.0,
            factor in 1.05f64..5.0,
        ) {
            let m = DMatrix::from_fn(p, p, |i, j| entries[i * 4 + j]);
            let a = &m - DMatrix::identity(p, p) * (converged(spectral_abscissa(&m))? + margin);
            let b = DVector::from_fn(p, |i, _| input[i]);
            prop_assume!(b.norm() > 0.1);
            let q = spd(p, &weights);
            let limit = gamma_star(&a, &b, &q).expect("Hurwitz by construction");
            prop_assert!(!converged(hamiltonian_has_imaginary_eigenvalue(&a, &b, &q, limit * 1.001))?);
            prop_assert!(converged(hamiltonian_has_imaginary_eigenvalue(&a, &b, &q, limit * 0.999))?);
            let solution = solve(&a, &b, &q, limit * factor).expect("feasible");
            prop_assert!(solution.residual < 1e-9, "residual {}", solution.residual);
            prop_assert!(Cholesky::new(solution.p.clone()).is_some());
            let stable = closed_loop(&a, &b, &solution.p, (limit * factor).powi(-2));
            prop_assert!(converged(spectral_abscissa(&stable))? < 0.0);
        }
    }
}
