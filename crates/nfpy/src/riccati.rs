//! The Riccati design (35), mirroring `nfcore::riccati`: the companion matrix of the error dynamics, the smallest
//! feasible attenuation level γ* and the stabilising solution `P`.

use nalgebra::{DMatrix, DVector};
use nfcore::riccati;
use numpy::PyArrayDyn;
use pyo3::prelude::*;

use crate::convert::{read_any, read_shape, to_array};
use crate::error::{self, from_core};

/// The side of a square matrix argument, from a 1-D companion argument or a 2-D `(p, p)` one.
fn order_of(shape: &[usize], name: &str) -> PyResult<usize> {
    match *shape {
        [p, q] if p == q && p > 0 => Ok(p),
        _ => Err(error::dimension(name, shape, "(p, p) with p >= 1")),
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
///     If ``alpha`` is not 1-D and non-empty.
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
    if !matches!(*shape, [p] if p > 0) {
        return Err(error::dimension("alpha", &shape, "(p,) with p >= 1"));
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
pub fn gamma_star(A: &Bound<'_, PyAny>, b: &Bound<'_, PyAny>, Q: &Bound<'_, PyAny>) -> PyResult<f64> {
    let (a, b, q) = design_matrices(A, b, Q)?;
    from_core(riccati::gamma_star(&a, &b, &q))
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
    rho: f64,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let (a, b, q) = design_matrices(A, b, Q)?;
    let solution = from_core(riccati::solve(&a, &b, &q, rho))?;
    matrix_to_array(py, &solution.p)
}

/// The input vector ``b = (0, ..., 0, 1)`` of the error dynamics (40).
///
/// Parameters
/// ----------
/// p : int
///     The relative degree, ``>= 1``.
///
/// Returns
/// -------
/// numpy.ndarray
///     Shape ``(p,)``.
///
/// Raises
/// ------
/// DesignError
///     If ``p < 1``.
///
/// Examples
/// --------
/// >>> from neurofuzzy import input_vector
/// >>> input_vector(3).tolist()
/// [0.0, 0.0, 1.0]
#[pyfunction]
pub fn input_vector<'py>(py: Python<'py>, p: i64) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let order = usize::try_from(p)
        .ok()
        .filter(|&p| p > 0)
        .ok_or_else(|| error::design(format!("`p` = {p} must be a relative degree >= 1")))?;
    let b = riccati::input_vector(nalgebra::Dyn(order));
    to_array(py, &[order], b.as_slice().to_vec())
}
