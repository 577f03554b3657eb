//! The Riccati design (35), mirroring `nfcore::riccati`: the companion matrix of the error dynamics, the smallest
//! feasible attenuation level γ* and the stabilising solution `P`.

use nalgebra::{Cholesky, DMatrix, DVector};
use nfcore::riccati;
use numpy::PyArrayDyn;
use pyo3::prelude::*;

use crate::convert::{self, read_any, read_shape, real, to_array};
use crate::error::{self, from_core};
use crate::limits::{self, MAX_ORDER};

/// The side of a square matrix argument `(p, p)`, within [`MAX_ORDER`].
fn order_of(shape: &[usize], name: &str) -> PyResult<usize> {
    match *shape {
        [p, q] if p == q && p > 0 => limits::order(name, shape, p),
        _ => Err(error::dimension(
            name,
            shape,
            &format!("(p, p) with 1 <= p <= {MAX_ORDER}"),
        )),
    }
}

/// `A`, `b` and `Q` as nalgebra values, with their shapes checked against each other.
pub(crate) fn design_matrices(
    a: &Bound<'_, PyAny>,
    b: &Bound<'_, PyAny>,
    q: &Bound<'_, PyAny>,
) -> PyResult<(DMatrix<f64>, DVector<f64>, DMatrix<f64>)> {
    let (shape, values) = read_any(a, "A")?;
    let p = order_of(&shape, "A")?;
    let b = read_shape(b, "b", &[p])?;
    let q = read_shape(q, "Q", &[p, p])?;
    Ok((
        DMatrix::from_row_slice(p, p, &values),
        DVector::from_vec(b),
        DMatrix::from_row_slice(p, p, &q),
    ))
}

/// An nfcore result of `gamma_star` or `solve`, with its errors naming the Python arguments `A`, `b`, `Q` (the
/// core's names are lower case) and saying what `A` must be.
fn named<T>(result: nfcore::Result<T>) -> PyResult<T> {
    let python = |name: &str| {
        match name {
            "a" => "A",
            "q" => "Q",
            other => other,
        }
        .to_string()
    };
    match result {
        Err(nfcore::Error::NotHurwitz(_)) => Err(error::design(
            "`A` must be Hurwitz: every eigenvalue with a negative real part (companion(alpha) of a Hurwitz alpha)"
                .into(),
        )),
        Err(nfcore::Error::NonFinite(name)) => Err(error::non_finite(&python(name))),
        other => from_core(other),
    }
}

/// A square matrix as a new `(p, p)` array.
pub(crate) fn matrix_to_array<'py>(py: Python<'py>, m: &DMatrix<f64>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    to_array(py, &[m.nrows(), m.ncols()], m.transpose().as_slice().to_vec())
}

/// The companion matrix ``A`` of the error dynamics (24), (40).
///
/// Parameters
/// ----------
/// alpha : array_like
///     Shape ``(p,)``: ``alpha[0]`` multiplies the position error, so the characteristic polynomial is
///     ``s^p + alpha[p-1] s^(p-1) + ... + alpha[0]``.
///
/// Returns
/// -------
/// numpy.ndarray
///     Shape ``(p, p)``: ones on the superdiagonal, ``-alpha`` in the last row.
///
/// Raises
/// ------
/// DimensionError
///     If ``alpha`` is not 1-D with ``1 <= p <= 32`` entries.
/// NonFiniteError
///     If ``alpha`` holds NaN or infinity.
///
/// Examples
/// --------
/// >>> from neurofuzzy import companion
/// >>> companion([10.0, 100.0]).tolist()
/// [[0.0, 1.0], [-10.0, -100.0]]
#[pyfunction]
pub fn companion<'py>(py: Python<'py>, alpha: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let (shape, values) = read_any(alpha, "alpha")?;
    match *shape {
        [p] if (1..=MAX_ORDER).contains(&p) => {}
        _ => {
            return Err(error::dimension(
                "alpha",
                &shape,
                &format!("(p,) with 1 <= p <= {MAX_ORDER}"),
            ));
        }
    }
    let a = from_core(riccati::companion(&DVector::from_vec(values)))?;
    matrix_to_array(py, &a)
}

/// The smallest feasible attenuation level of the Riccati design (35).
///
/// Parameters
/// ----------
/// A : array_like
///     The Hurwitz matrix of the error dynamics, shape ``(p, p)`` (see :func:`companion`).
/// b : array_like
///     The input vector, shape ``(p,)``; ``(0, ..., 0, 1)`` for the controller.
/// Q : array_like
///     The symmetric positive definite weight, shape ``(p, p)``.
///
/// Returns
/// -------
/// float
///     ``gamma* = ||Q^1/2 (sI - A)^-1 b||_inf``; (35) has a stabilising solution for every ``rho > gamma*``.
///
/// Raises
/// ------
/// DimensionError
///     If the shapes do not match.
/// DesignError
///     If ``A`` is not Hurwitz or ``Q`` is not symmetric positive definite.
/// NonFiniteError
///     If an entry is NaN or infinite.
///
/// Examples
/// --------
/// >>> from neurofuzzy import companion, gamma_star
/// >>> round(gamma_star(companion([10.0, 100.0]), [0.0, 1.0], [[10.0, 0.0], [0.0, 10.0]]), 4)
/// 0.3162
#[pyfunction]
#[pyo3(name = "gamma_star")]
#[allow(non_snake_case)]
pub fn gamma_star(py: Python<'_>, A: &Bound<'_, PyAny>, b: &Bound<'_, PyAny>, Q: &Bound<'_, PyAny>) -> PyResult<f64> {
    let (a, b, q) = design_matrices(A, b, Q)?;
    named(py.detach(|| riccati::gamma_star(&a, &b, &q)))
}

/// The stabilising solution ``P`` of the Riccati equation (35).
///
/// Parameters
/// ----------
/// A : array_like
///     The Hurwitz matrix of the error dynamics, shape ``(p, p)``.
/// b : array_like
///     The input vector, shape ``(p,)``.
/// Q : array_like
///     The symmetric positive definite weight, shape ``(p, p)``.
/// rho : float
///     The attenuation level, ``> gamma_star(A, b, Q)``.
///
/// Returns
/// -------
/// numpy.ndarray
///     ``P = P^T > 0`` of shape ``(p, p)`` with ``A^T P + P A + P b b^T P / rho^2 + Q = 0`` and
///     ``A + b b^T P / rho^2`` Hurwitz.
///
/// Raises
/// ------
/// InfeasibleDesignError
///     If ``rho <= gamma*``; the exception carries ``gamma_star`` and ``rho``.
/// DimensionError
///     If the shapes do not match.
/// DesignError
///     If ``rho <= 0``, ``A`` is not Hurwitz or ``Q`` is not symmetric positive definite.
/// ConvergenceError
///     If the Newton-Kleinman iteration stalls.
/// NonFiniteError
///     If an entry is NaN or infinite.
///
/// Notes
/// -----
/// The paper's ``rho = 0.02`` for the pendulum is infeasible::
///
///     A^T P + P A + rho^-2 P b b^T P + Q = 0                                  (35)
///
/// Examples
/// --------
/// >>> from neurofuzzy import companion, solve_riccati
/// >>> P = solve_riccati(companion([10.0, 100.0]), [0.0, 1.0], [[10.0, 0.0], [0.0, 10.0]], 0.5)
/// >>> P.round(2).tolist()
/// [[56.78, 0.56], [0.56, 0.06]]
#[pyfunction]
#[allow(non_snake_case)]
pub fn solve_riccati<'py>(
    py: Python<'py>,
    A: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    Q: &Bound<'py, PyAny>,
    rho: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let rho = real(rho, "rho")?;
    let (a, b, q) = design_matrices(A, b, Q)?;
    let solution = named(py.detach(|| riccati::solve(&a, &b, &q, rho)))?;
    matrix_to_array(py, &solution.p)
}

/// The input vector ``b = (0, ..., 0, 1)`` of the error dynamics (40).
///
/// Parameters
/// ----------
/// order : int
///     The order ``p`` (relative degree), ``1 <= p <= 32``.
///
/// Returns
/// -------
/// numpy.ndarray
///     Shape ``(p,)``.
///
/// Raises
/// ------
/// DesignError
///     If ``order`` is outside ``[1, 32]``.
/// TypeError
///     If ``order`` is not an int.
///
/// Examples
/// --------
/// >>> from neurofuzzy import input_vector
/// >>> input_vector(3).tolist()
/// [0.0, 0.0, 1.0]
#[pyfunction]
pub fn input_vector<'py>(py: Python<'py>, order: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let order = convert::integer(order, "order", 1, MAX_ORDER)?;
    let b = riccati::input_vector(nalgebra::Dyn(order));
    to_array(py, &[order], b.as_slice().to_vec())
}

/// Checks that α_i (row `i` of `alpha`) makes the error dynamics (24) stable, with nfcore's error naming `alpha`,
/// the subsystem and the root (positive coefficients are not enough for `p ≥ 3`).
pub(crate) fn check_hurwitz(i: usize, alpha: &[f64]) -> PyResult<()> {
    from_core(nfcore::hurwitz::check_hurwitz(&DVector::from_column_slice(alpha), i))
}

/// Checks the user-given `P_i` of `riccati`, already found symmetric positive definite by the design, against the
/// error dynamics of `alpha` (column `i` is α_i, `companions[i]` its companion matrix).
///
/// With `weights = Some((Q, ρ))`, each `P_i` must solve (35) for `Q_i` and ρ (nfcore's check, with the residual in
/// the error). Without, `P_i` must solve (35) for *some* `Q > 0` and ρ, which holds exactly when `Aᵀ P + P A` is
/// negative definite (then ρ large enough leaves `Q > 0`).
pub(crate) fn check_given(
    alpha: &DMatrix<f64>,
    companions: &[DMatrix<f64>],
    riccati: &DVector<DMatrix<f64>>,
    weights: Option<(&[DMatrix<f64>], f64)>,
) -> PyResult<()> {
    if let Some((q, rho)) = weights {
        return from_core(riccati::check_subsystem_solutions_with_weights(
            alpha,
            |i| &q[i],
            rho,
            riccati,
        ));
    }
    for (i, (a, p)) in companions.iter().zip(riccati.iter()).enumerate() {
        if Cholesky::new(-(a.transpose() * p + p * a)).is_none() {
            return Err(error::design(format!(
                "`riccati[{i}]` solves (35) for no Q > 0 and rho: A^T P + P A must be negative definite, with A the \
                 companion matrix of `alpha[{i}]`; leave out `riccati` to have P solved"
            )));
        }
    }
    Ok(())
}
