//! Initial credits by least squares (§6.2), mirroring `nfcore::init`.

use nfcore::init::{Fit, fit_credits as core_fit};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{self, choice, instance, read_any, real, to_array};
use crate::design::Design;
use crate::error::{self, from_core};
use crate::limits;

/// Initial credits by least squares (section 6.2): ``omega_ij`` such that ``G^(x_k)`` matches the nominal
/// ``G0(x_k)`` at the sample points, element by element.
///
/// Parameters
/// ----------
/// design : Design
///     The design (rule bases, symmetric variant, bound on ``omega``) the fit is for (pass the result's
///     ``omega`` to :class:`Parameters`).
/// states : array_like
///     The sample points, shape ``(K, n*p)`` (or ``(K, n, p)``), ordered like the controller's ``x``.
/// g0 : array_like
///     ``G0(x_k)`` at each point, shape ``(K, n, n)``.
/// method : {"minimum_norm", "ridge"}
///     The minimum-norm least-squares solution (exact with fewer points than rules) or ridge regression.
/// tolerance : float
///     For ``"minimum_norm"``: singular values below ``tolerance * sigma_max`` count as zero. Default 1e-10.
/// lam : float, optional
///     For ``"ridge"`` (required there): the penalty ``lambda > 0`` on ``|omega|^2``.
///
/// Returns
/// -------
/// dict
///     ``omega`` (shape ``(n, n, m)``, clipped to the bound on ``omega``), ``rms_residual`` and
///     ``max_residual`` (of ``G^ - G0`` over all points and entries, floats) and ``clipped`` (int, how many
///     credits the bound clipped).
///
/// Raises
/// ------
/// DimensionError
///     If the shapes do not match the design, or the fit is too large to finish in seconds (points × rules above
///     ``2**24``, or ``min(points, rules)**2 * max(points, rules)`` above ``2**33``).
/// DesignError
///     If there is no point, ``method`` is unknown, ``lam`` is missing for ``"ridge"`` or a tolerance or
///     penalty is not positive.
/// NonFiniteError
///     If a value is NaN or infinite, or ``g0`` is so large that the fit overflows.
/// ConvergenceError
///     If the SVD fails.
///
/// Notes
/// -----
/// ::
///
///     minimise over omega_ij:  sum_k (a_i(x_k) . omega_ij + delta_ij - G0_ij(x_k))^2
///
/// The symmetric variant fits ``(G0_ij + G0_ji) / 2`` once for both credits.
///
/// Examples
/// --------
/// >>> from neurofuzzy import Design, GridRuleBase, Membership, fit_credits
/// >>> base = GridRuleBase([0], [[Membership.gaussian(-1.0, 1.0), Membership.gaussian(1.0, 1.0)]])
/// >>> d = Design(base, [[10.0, 100.0]], gain_centres=1.0, gain_spreads=1.0, gain_credits=1.0,
/// ...            bound_centres=10.0, bound_spreads=1.0, bound_credits=2.0, deadzone=0.0)
/// >>> fit = fit_credits(d, [[0.0, 0.0]], [[[1.5]]])
/// >>> # Both rules fire with exp(-1) at 0: the minimum-norm credits are 0.5 a / |a|^2 = e / 4 each.
/// >>> fit["omega"].round(6).tolist(), bool(fit["max_residual"] < 1e-12)
/// ([[[0.67957, 0.67957]]], True)
#[pyfunction]
#[pyo3(signature = (design, states, g0, method = None, tolerance = None, lam = None))]
pub fn fit_credits<'py>(
    py: Python<'py>,
    design: &Bound<'py, PyAny>,
    states: &Bound<'py, PyAny>,
    g0: &Bound<'py, PyAny>,
    method: Option<&Bound<'py, PyAny>>,
    tolerance: Option<&Bound<'py, PyAny>>,
    lam: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let design = instance::<Design>(design, "design")?.0;
    let (n, p, m) = (design.subsystems(), design.order(), design.rules());
    let method = match method {
        Some(x) => choice(x, "method", &["minimum_norm", "ridge"])?,
        None => "minimum_norm",
    };
    let fit = match (method, lam) {
        ("minimum_norm", None) => Fit::MinimumNorm {
            tolerance: convert::real_or(tolerance, "tolerance", 1e-10)?,
        },
        ("minimum_norm", Some(_)) => {
            return Err(error::design("`lam` applies only with method=\"ridge\"".into()));
        }
        (_, Some(lambda)) => Fit::Ridge {
            lambda: real(lambda, "lam")?,
        },
        (_, None) => return Err(error::design("`lam` is required with method=\"ridge\"".into())),
    };
    let (state_shape, state_values) = read_any(states, "states")?;
    let points = match *state_shape {
        [k, w] if w == n * p => k,
        [k, a, b] if a == n && b == p => k,
        _ => {
            return Err(error::dimension(
                "states",
                &state_shape,
                &format!("(K, {}) or (K, {n}, {p})", n * p),
            ));
        }
    };
    limits::fit("states", &state_shape, points, m)?;
    let (g_shape, g_values) = read_any(g0, "g0")?;
    if g_shape != [points, n, n] {
        return Err(error::dimension("g0", &g_shape, &format!("({points}, {n}, {n})")));
    }
    let result = from_core(py.detach(|| core_fit(&design, &state_values, &g_values, fit)))?;
    let finite = result.omega.iter().all(|v| v.is_finite())
        && result.rms_residual.is_finite()
        && result.max_residual.is_finite();
    if !finite {
        return Err(error::non_finite_result(
            "g0",
            "the least-squares fit overflowed: scale `g0` down",
        ));
    }
    let dict = PyDict::new(py);
    dict.set_item("omega", to_array(py, &[n, n, m], result.omega.as_slice().to_vec())?)?;
    dict.set_item("rms_residual", result.rms_residual)?;
    dict.set_item("max_residual", result.max_residual)?;
    dict.set_item("clipped", result.clipped)?;
    Ok(dict)
}
