//! The adaptive controller, mirroring `nfcore::{design, parameters, controller}` with runtime (`Dyn`) sizes:
//! the design is built and validated once in the constructor, the step reuses preallocated buffers.

use nalgebra::{DMatrix, DVector, Dyn};
use nfcore::riccati;
use nfcore::{Bounds, Counters, Design, Gains, Parameters, Projection, Reference, Settings, Supervisor};
use numpy::{PyArray1, PyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use crate::convert::{read_into, read_shape, scalar_or_shape, to_array};
use crate::error::{self, from_core};
use crate::membership::Shape;
use crate::rule_base::GridRuleBase;

pub(crate) type CoreController = nfcore::Controller<f64, Dyn, Dyn, Dyn, Dyn, Dyn>;
pub(crate) type CoreDesign = Design<f64, Dyn, Dyn, Dyn, Dyn, Dyn>;

/// One GridRuleBase shared by every subsystem, or one per subsystem.
#[derive(FromPyObject)]
enum RuleBases {
    Shared(GridRuleBase),
    Each(Vec<GridRuleBase>),
}

/// What one control step did.
///
/// Returned by :meth:`Controller.step`; every attribute is read-only.
///
/// Attributes
/// ----------
/// u : numpy.ndarray
///     The control of (32), shape ``(n,)``, to apply until the next step.
/// sigma : numpy.ndarray
///     The adaptation errors ``sigma_i = b^T P_i e_i``, shape ``(n,)``.
/// in_deadzone : bool
///     Whether ``sum_i sigma_i^2 <= d_0^2``, so adaptation held still (36).
/// adapted : bool
///     Whether the parameters changed in this step.
/// projected : int
///     How many parameter components the projection acted on.
/// supervisor_raised : int
///     Eigenvalues (``"spd"``) or diagonal entries (``"general"``) the supervisor raised.
/// coupling_scale : float
///     The coupling scale ``kappa`` of the general supervisor; 1 when the off-diagonal part was kept.
/// supervised : bool
///     Whether the supervisor changed the estimate of ``G`` at all.
/// lyapunov : float
///     ``V = 1/2 sum_i e_i^T P_i e_i``, the error part of the Lyapunov function.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> from neurofuzzy import Controller, GridRuleBase, Membership
/// >>> base = GridRuleBase([0], [[Membership.gaussian(0.0, 1.0)]])
/// >>> c = Controller(base, [[10.0, 100.0]], gain_centres=1.0, gain_spreads=1.0, gain_credits=1.0,
/// ...                bound_centres=10.0, bound_spreads=1.0, bound_credits=2.0, deadzone=0.0)
/// >>> result = c.step(np.zeros(2), np.zeros((1, 3)), 1e-3)
/// >>> result.u.tolist(), result.adapted
/// ([0.0], False)
#[pyclass(module = "neurofuzzy", frozen, get_all)]
pub struct StepResult {
    u: Py<PyArray1<f64>>,
    sigma: Py<PyArray1<f64>>,
    in_deadzone: bool,
    adapted: bool,
    projected: usize,
    supervisor_raised: usize,
    coupling_scale: f64,
    supervised: bool,
    lyapunov: f64,
}

#[pymethods]
impl StepResult {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "StepResult(u={}, sigma={}, in_deadzone={}, adapted={}, projected={}, supervisor_raised={}, \
             coupling_scale={:?}, supervised={}, lyapunov={:?})",
            self.u.bind(py).repr()?,
            self.sigma.bind(py).repr()?,
            py_bool(self.in_deadzone),
            py_bool(self.adapted),
            self.projected,
            self.supervisor_raised,
            self.coupling_scale,
            py_bool(self.supervised),
            self.lyapunov
        ))
    }
}

fn py_bool(value: bool) -> &'static str {
    if value { "True" } else { "False" }
}

/// The adaptive neuro-fuzzy decoupling controller of sections 4-5: the control law (32) with the
/// nonsingularity supervisor and the deadzone adaptation (34)-(39).
///
/// Parameters
/// ----------
/// rule_bases : GridRuleBase or sequence of GridRuleBase
///     The x-rule base of every subsystem (one shared) or of each subsystem (``n`` of them, with equal rule
///     counts). Each reads the state ``x = (y_1, y_1', ..., y_1^(p-1), y_2, ...)``.
/// alpha : array_like
///     Shape ``(n, p)``: row ``i`` is ``alpha_i`` of (24), ``alpha[i, 0]`` multiplying the position error; all
///     ``> 0``.
/// q : float or array_like
///     The weight ``Q_i`` of (35): a float (``q I``), a ``(p, p)`` array for every subsystem or ``(n, p, p)``.
///     Default 10.0. Unused when ``riccati`` is given.
/// rho : float
///     The attenuation level of (35), ``> gamma*``. Default 0.5. Unused when ``riccati`` is given.
/// riccati : array_like, optional
///     Explicit ``P_i`` matrices, shape ``(n, p, p)``, symmetric positive definite.
/// shape : Shape, optional
///     The consequent shape whose inverse gives the spread regressor; default TYPE III with ``b = 2``.
/// gain_centres : float or array_like
///     The adaptation gains ``R_i^-1`` of ``theta_c``: a float or shape ``(n,)``, ``> 0``.
/// gain_spreads : float or array_like
///     The gains of ``theta_a``: a float or shape ``(n,)``, ``> 0``.
/// gain_credits : float or array_like
///     The gains of ``omega_ij``: a float or shape ``(n, n)``, ``> 0`` (symmetric in the symmetric variant).
/// bound_centres : float
///     The box ``M`` of (36) on every ``|theta_c|`` component, ``> 0``.
/// bound_spreads : float
///     The bound on every ``|theta_a|`` component, ``> 0``.
/// bound_credits : float
///     The bound on every ``|omega|`` component, ``> 0``.
/// boundary_layer : float
///     The boundary layer ``eps*`` of (37), ``> 0``. Default 0.05.
/// deadzone : float
///     The deadzone size ``d_0 >= 0`` of (36).
/// supervisor : {"spd", "general"}
///     ``"spd"`` keeps the eigenvalues of the symmetric part of ``G^`` at or above ``delta`` (plants with a
///     symmetric positive definite ``G``); ``"general"`` keeps ``G^_ii >= delta_diagonal`` and shrinks the
///     coupling until ``sigma_min(G^) >= delta_singular``.
/// delta : float
///     The eigenvalue floor of ``"spd"``, and the default ``delta_diagonal``. Default 0.1.
/// delta_diagonal : float, optional
///     The diagonal floor of ``"general"`` (default ``delta``).
/// delta_singular : float, optional
///     The singular-value floor of ``"general"``, ``<= delta_diagonal`` (default ``delta_diagonal``).
/// projection : {"componentwise", "radial"}
///     The projection onto the box ``M``: smooth per component (keeps every bound) or the paper's radial
///     (36)-(37).
/// symmetric : bool
///     The symmetric-G variant (39): one shared rule base, ``omega_ij = omega_ji`` kept exactly.
/// adapt_spreads : bool
///     Whether ``theta_a`` adapts. Default True.
/// theta_c : array_like, optional
///     Initial ``theta_c``, shape ``(n, m)``; default zeros.
/// theta_a : array_like, optional
///     Initial ``theta_a``, shape ``(n, m)``; default zeros.
/// omega : array_like, optional
///     Initial credits, shape ``(n, n, m)`` with ``omega[i, j] = omega_ij``; default ones for ``omega_ii`` and
///     zeros off the diagonal.
///
/// Raises
/// ------
/// DimensionError
///     If an array has the wrong shape (the message names it, with the shape it had and the one it needs).
/// DesignError
///     If a gain, bound or ``alpha`` is not positive, the deadzone is negative, a setting is unknown, the
///     symmetric variant lacks a shared rule base or symmetric gains, or an initial parameter lies outside the
///     box.
/// InfeasibleDesignError
///     If ``rho`` is below ``gamma*`` of some subsystem.
/// NonFiniteError
///     If a value is NaN or infinite.
///
/// Notes
/// -----
/// Per step, with ``e_i = x_i - x_id`` and the firing strengths ``a_i``::
///
///     f_i  = theta_c_i . a_i - theta_a_i . s_i,    s_i = a_i L^-1(a_i)         (25), (27)
///     G_ij = omega_ij . a_i + delta_ij                                         (27), (30)
///     r_i  = y_id^(p) - alpha_i . e_i                                          (24)
///     u    = G^-1 (f + r)                                                      (32)
///     theta_i += dt R_i^-1 w_i sigma_i,   w_i = (-a_i, s_i, a_i u_1, ..., a_i u_n)    (34)
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> from neurofuzzy import Controller, GridRuleBase, Membership
/// >>> base = GridRuleBase([0, 1], [[Membership.gaussian(-1.0, 1.0), Membership.gaussian(1.0, 1.0)]] * 2)
/// >>> c = Controller(base, [[10.0, 100.0]], gain_centres=50.0, gain_spreads=100.0, gain_credits=1.0,
/// ...                bound_centres=15.0, bound_spreads=6.0, bound_credits=2.0, deadzone=0.0)
/// >>> c.n, c.p, c.m
/// (1, 2, 4)
/// >>> result = c.step([0.1, 0.0], [[0.0, 0.0, 0.0]], 1e-3)
/// >>> result.adapted, round(float(result.u[0]), 3)
/// (True, -0.647)
#[pyclass(module = "neurofuzzy")]
pub struct Controller {
    core: CoreController,
    /// The state buffer: column `i` is `x_i`.
    x: DMatrix<f64>,
    /// The reference as read, `(n, p+1)` in C order.
    reference_rows: Vec<f64>,
    /// The reference buffer.
    reference: Reference<f64, Dyn, Dyn>,
}

/// A string setting, with a design error listing the allowed values.
fn choice<'a>(name: &str, value: &str, allowed: &[&'a str]) -> PyResult<&'a str> {
    allowed
        .iter()
        .copied()
        .find(|&a| a == value)
        .ok_or_else(|| error::design(format!("`{name}` = {value:?} must be one of {allowed:?}")))
}

/// A matrix from values in C order.
fn row_major(rows: usize, cols: usize, values: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(rows, cols, values)
}

#[pymethods]
impl Controller {
    #[new]
    #[pyo3(signature = (
        rule_bases, alpha, *, q = None, rho = 0.5, riccati = None, shape = None, gain_centres, gain_spreads,
        gain_credits, bound_centres, bound_spreads, bound_credits, boundary_layer = 0.05, deadzone,
        supervisor = "spd", delta = 0.1, delta_diagonal = None, delta_singular = None,
        projection = "componentwise", symmetric = false, adapt_spreads = true, theta_c = None, theta_a = None,
        omega = None
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        rule_bases: RuleBases,
        alpha: &Bound<'_, PyAny>,
        q: Option<&Bound<'_, PyAny>>,
        rho: f64,
        riccati: Option<&Bound<'_, PyAny>>,
        shape: Option<Shape>,
        gain_centres: &Bound<'_, PyAny>,
        gain_spreads: &Bound<'_, PyAny>,
        gain_credits: &Bound<'_, PyAny>,
        bound_centres: f64,
        bound_spreads: f64,
        bound_credits: f64,
        boundary_layer: f64,
        deadzone: f64,
        supervisor: &str,
        delta: f64,
        delta_diagonal: Option<f64>,
        delta_singular: Option<f64>,
        projection: &str,
        symmetric: bool,
        adapt_spreads: bool,
        theta_c: Option<&Bound<'_, PyAny>>,
        theta_a: Option<&Bound<'_, PyAny>>,
        omega: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (alpha_shape, alpha_values) = crate::convert::read_any(alpha, "alpha")?;
        let (n, p) = match *alpha_shape {
            [n, p] if n > 0 && p > 0 => (n, p),
            _ => return Err(error::dimension("alpha", &alpha_shape, "(n, p) with n, p >= 1")),
        };
        let bases: Vec<GridRuleBase> = match rule_bases {
            RuleBases::Shared(base) => vec![base; n],
            RuleBases::Each(bases) if bases.len() == n => bases,
            RuleBases::Each(bases) => {
                return Err(error::dimension(
                    "rule_bases",
                    &[bases.len()],
                    &format!("({n},) to match alpha"),
                ));
            }
        };
        // alpha: row i is α_i, which is column i of nfcore's p×n matrix: the same memory.
        let alpha_matrix = DMatrix::from_column_slice(p, n, &alpha_values);

        let riccati_matrices: Vec<DMatrix<f64>> = match riccati {
            Some(given) => read_shape(given, "riccati", &[n, p, p])?
                .chunks_exact(p * p)
                .map(|c| row_major(p, p, c))
                .collect(),
            None => {
                let weights = match q {
                    None => vec![DMatrix::identity(p, p) * 10.0; n],
                    Some(q) => q_matrices(q, n, p)?,
                };
                let b = riccati::input_vector(Dyn(p));
                let mut out = Vec::with_capacity(n);
                for (i, weight) in weights.iter().enumerate() {
                    let a = from_core(riccati::companion(&DVector::from_column_slice(
                        alpha_matrix.column(i).as_slice(),
                    )))?;
                    out.push(from_core(riccati::solve(&a, &b, weight, rho))?.p);
                }
                out
            }
        };

        let gains = Gains {
            centres: DVector::from_vec(scalar_or_shape(gain_centres, "gain_centres", &[n])?),
            spreads: DVector::from_vec(scalar_or_shape(gain_spreads, "gain_spreads", &[n])?),
            credits: row_major(n, n, &scalar_or_shape(gain_credits, "gain_credits", &[n, n])?),
        };
        let supervisor = match choice("supervisor", supervisor, &["spd", "general"])? {
            "spd" => {
                if delta_diagonal.is_some() || delta_singular.is_some() {
                    return Err(error::design(
                        "`delta_diagonal` and `delta_singular` apply only with supervisor=\"general\"".into(),
                    ));
                }
                Supervisor::SymmetricPositiveDefinite { delta }
            }
            _ => {
                let delta_diagonal = delta_diagonal.unwrap_or(delta);
                Supervisor::General {
                    delta_diagonal,
                    delta_singular: delta_singular.unwrap_or(delta_diagonal),
                }
            }
        };
        let projection = match choice("projection", projection, &["componentwise", "radial"])? {
            "componentwise" => Projection::Componentwise,
            _ => Projection::Radial,
        };
        let settings = Settings {
            bounds: Bounds {
                centres: bound_centres,
                spreads: bound_spreads,
                credits: bound_credits,
                boundary_layer,
            },
            deadzone,
            supervisor,
            projection,
            symmetric,
            adapt_spreads,
        };
        let shape = shape.map_or(nfcore::Shape::TypeIII { b: 2.0 }, |s| s.0);
        let design = from_core(CoreDesign::new(
            DVector::from_iterator(n, bases.into_iter().map(|b| b.0)),
            shape,
            alpha_matrix,
            DVector::from_vec(riccati_matrices),
            gains,
            settings,
        ))?;

        let m = design.rules();
        let theta_c = match theta_c {
            Some(v) => read_shape(v, "theta_c", &[n, m])?,
            None => vec![0.0; n * m],
        };
        let theta_a = match theta_a {
            Some(v) => read_shape(v, "theta_a", &[n, m])?,
            None => vec![0.0; n * m],
        };
        let omega = match omega {
            Some(v) => read_shape(v, "omega", &[n, n, m])?,
            None => unit_credits(n, m),
        };
        let parameters = from_core(Parameters::from_slices(n, m, &theta_c, &theta_a, &omega))?;
        let core = from_core(CoreController::new(design, parameters))?;
        Ok(Self::from_core(core))
    }

    /// The number of subsystems ``n``.
    #[getter]
    fn n(&self) -> usize {
        self.core.design().subsystems()
    }

    /// The relative degree ``p``.
    #[getter]
    fn p(&self) -> usize {
        self.core.design().order()
    }

    /// The number of rules ``m`` of each rule base.
    #[getter]
    fn m(&self) -> usize {
        self.core.design().rules()
    }

    /// One control step: measures ``x``, tracks ``reference`` and adapts over the control period ``dt``.
    ///
    /// Parameters
    /// ----------
    /// x : array_like
    ///     The state, shape ``(n*p,)`` ordered ``(y_1, y_1', ..., y_1^(p-1), y_2, ...)`` or ``(n, p)`` with row
    ///     ``i`` = ``x_i``.
    /// reference : array_like
    ///     Shape ``(n, p+1)``: row ``i`` is ``(y_id, y_id', ..., y_id^(p))``.
    /// dt : float
    ///     The control period, ``> 0``.
    ///
    /// Returns
    /// -------
    /// StepResult
    ///
    /// Raises
    /// ------
    /// DimensionError
    ///     If ``x`` or ``reference`` has the wrong shape.
    /// NonFiniteError
    ///     If an input is NaN or infinite.
    /// DesignError
    ///     If ``dt <= 0``.
    /// SingularError
    ///     If the supervised estimate of ``G`` could not be solved.
    ///
    /// Notes
    /// -----
    /// On error no parameter or counter changes.
    fn step(
        &mut self,
        py: Python<'_>,
        x: &Bound<'_, PyAny>,
        reference: &Bound<'_, PyAny>,
        dt: f64,
    ) -> PyResult<StepResult> {
        self.load(x, reference)?;
        let report = from_core(self.core.step(&self.x, &self.reference, dt))?;
        Ok(StepResult {
            u: PyArray1::from_slice(py, report.u.as_slice()).unbind(),
            sigma: PyArray1::from_slice(py, report.sigma.as_slice()).unbind(),
            in_deadzone: report.in_deadzone,
            adapted: report.adapted,
            projected: report.projected,
            supervisor_raised: report.supervisor.raised,
            coupling_scale: report.supervisor.coupling_scale,
            supervised: report.supervisor.intervened(),
            lyapunov: report.lyapunov,
        })
    }

    /// The control ``u`` of (32) with the current parameters, without adapting or counting.
    ///
    /// Parameters
    /// ----------
    /// x : array_like
    ///     The state, shape ``(n*p,)`` or ``(n, p)``.
    /// reference : array_like
    ///     Shape ``(n, p+1)``.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Shape ``(n,)``.
    ///
    /// Raises
    /// ------
    /// DimensionError
    ///     If ``x`` or ``reference`` has the wrong shape.
    /// NonFiniteError
    ///     If an input is NaN or infinite.
    /// SingularError
    ///     If the supervised estimate of ``G`` could not be solved.
    fn evaluate<'py>(
        &mut self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        reference: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.load(x, reference)?;
        let u = from_core(self.core.evaluate(&self.x, &self.reference))?;
        Ok(PyArray1::from_slice(py, u.as_slice()))
    }

    /// The cascade view of section 4.2, (26)-(31), for inspection: no supervisor, no adaptation.
    ///
    /// Parameters
    /// ----------
    /// x : array_like
    ///     The state, shape ``(n*p,)`` or ``(n, p)``.
    /// reference : array_like
    ///     Shape ``(n, p+1)``.
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``d`` (the diagonal part of ``G^``, ``(n, n)``), ``c`` (the off-diagonal part), ``u0 = D^-1 (f + r)``
    ///     (``(n,)``), ``w = -(I + C^-1 D)^-1`` and ``cascade_u = (I + W) u0`` (``None`` where ``C`` is
    ///     singular, always for ``n = 1``), and ``u`` of (32) from the unsupervised ``G^``.
    ///
    /// Raises
    /// ------
    /// DimensionError
    ///     If ``x`` or ``reference`` has the wrong shape.
    /// NonFiniteError
    ///     If an input is NaN or infinite.
    /// SingularError
    ///     If ``D^`` or ``G^`` is singular.
    fn cascade<'py>(
        &mut self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        reference: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        self.load(x, reference)?;
        let cascade = from_core(self.core.cascade(&self.x, &self.reference))?;
        let n = cascade.u.len();
        let dict = PyDict::new(py);
        let square = |m: &DMatrix<f64>| to_array(py, &[n, n], m.transpose().as_slice().to_vec());
        let vector = |v: &DVector<f64>| to_array(py, &[n], v.as_slice().to_vec());
        dict.set_item("d", square(&cascade.d)?)?;
        dict.set_item("c", square(&cascade.c)?)?;
        dict.set_item("u0", vector(&cascade.u0)?)?;
        dict.set_item("w", cascade.w.as_ref().map(square).transpose()?)?;
        dict.set_item("cascade_u", cascade.cascade_u.as_ref().map(vector).transpose()?)?;
        dict.set_item("u", vector(&cascade.u)?)?;
        Ok(dict)
    }

    /// A copy of the learned parameters.
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``theta_c`` and ``theta_a`` of shape ``(n, m)`` and ``omega`` of shape ``(n, n, m)`` with
    ///     ``omega[i, j] = omega_ij``.
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (n, m) = (self.n(), self.m());
        let theta = self.core.parameters();
        let dict = PyDict::new(py);
        dict.set_item("theta_c", to_array(py, &[n, m], theta.theta_c.as_slice().to_vec())?)?;
        dict.set_item("theta_a", to_array(py, &[n, m], theta.theta_a.as_slice().to_vec())?)?;
        dict.set_item("omega", to_array(py, &[n, n, m], theta.omega.as_slice().to_vec())?)?;
        Ok(dict)
    }

    /// Replaces some or all learned parameters; the others keep their values.
    ///
    /// Parameters
    /// ----------
    /// theta_c : array_like, optional
    ///     Shape ``(n, m)``.
    /// theta_a : array_like, optional
    ///     Shape ``(n, m)``.
    /// omega : array_like, optional
    ///     Shape ``(n, n, m)``; symmetric in ``(i, j)`` for the symmetric variant.
    ///
    /// Raises
    /// ------
    /// DimensionError
    ///     If an array has the wrong shape.
    /// NonFiniteError
    ///     If a value is NaN or infinite.
    /// DesignError
    ///     If a component lies outside the box ``M`` widened by ``eps*``, or the credits are not symmetric in
    ///     the symmetric variant.
    ///
    /// Notes
    /// -----
    /// The new parameters are validated whole: on error nothing changes.
    #[pyo3(signature = (theta_c = None, theta_a = None, omega = None))]
    fn set_parameters(
        &mut self,
        theta_c: Option<&Bound<'_, PyAny>>,
        theta_a: Option<&Bound<'_, PyAny>>,
        omega: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let (n, m) = (self.n(), self.m());
        let mut next = self.core.parameters().clone();
        if let Some(v) = theta_c {
            next.theta_c.copy_from_slice(&read_shape(v, "theta_c", &[n, m])?);
        }
        if let Some(v) = theta_a {
            next.theta_a.copy_from_slice(&read_shape(v, "theta_a", &[n, m])?);
        }
        if let Some(v) = omega {
            next.omega.copy_from_slice(&read_shape(v, "omega", &[n, n, m])?);
        }
        from_core(self.core.set_parameters(next))
    }

    /// The Euclidean norms of ``theta_c_i``, ``theta_a_i`` and ``(omega_i1, ..., omega_in)`` per subsystem.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Shape ``(n, 3)``.
    fn parameter_norms<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.n();
        let theta = self.core.parameters();
        let values = (0..n)
            .flat_map(|i| {
                let (c, a, w) = theta.norms(i).unwrap_or((f64::NAN, f64::NAN, f64::NAN));
                [c, a, w]
            })
            .collect();
        to_array(py, &[n, 3], values)
    }

    /// Stops (``True``) or resumes (``False``) adaptation; the control law keeps running.
    ///
    /// Parameters
    /// ----------
    /// frozen : bool
    ///     Whether to freeze. Default True.
    #[pyo3(signature = (frozen = true))]
    fn freeze(&mut self, frozen: bool) {
        self.core.freeze(frozen);
    }

    /// Whether adaptation is frozen.
    #[getter]
    fn frozen(&self) -> bool {
        self.core.frozen()
    }

    /// Running totals since construction or the last :meth:`reset_counters`.
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``steps``, ``adaptations``, ``deadzone`` (steps inside it), ``supervisor_interventions`` and
    ///     ``projections`` (components projected, summed over steps), all int.
    fn counters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.core.counters();
        let dict = PyDict::new(py);
        dict.set_item("steps", c.steps)?;
        dict.set_item("adaptations", c.adaptations)?;
        dict.set_item("deadzone", c.deadzone)?;
        dict.set_item("supervisor_interventions", c.supervisor_interventions)?;
        dict.set_item("projections", c.projections)?;
        Ok(dict)
    }

    /// Zeroes the running totals.
    fn reset_counters(&mut self) {
        self.core.reset_counters();
    }

    /// The Riccati solutions ``P_i`` of (35), shape ``(n, p, p)``.
    #[getter]
    fn riccati<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (n, p) = (self.n(), self.p());
        let d = self.core.design();
        let values = (0..n)
            .filter_map(|i| d.riccati(i))
            .flat_map(|m| m.transpose().as_slice().to_vec())
            .collect();
        to_array(py, &[n, p, p], values)
    }

    /// The firing strengths ``a_i`` of subsystem ``i`` at the last step (or evaluation).
    ///
    /// Parameters
    /// ----------
    /// i : int
    ///     The subsystem, ``0 <= i < n``.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Shape ``(m,)``; zeros before the first step.
    ///
    /// Raises
    /// ------
    /// IndexError
    ///     If ``i`` is out of range.
    fn strengths<'py>(&self, py: Python<'py>, i: i64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let a = usize::try_from(i)
            .ok()
            .and_then(|i| self.core.strengths(i))
            .ok_or_else(|| error::index("i", i, self.n()))?;
        Ok(PyArray1::from_slice(py, a))
    }

    /// The implication locations ``c~_i^j = (theta_c - theta_a L^-1(a)) / omega_ii`` (23) of the last step.
    ///
    /// Parameters
    /// ----------
    /// i : int
    ///     The subsystem, ``0 <= i < n``.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Shape ``(m,)``; 0 for a rule with ``omega_ii^j = 0``.
    ///
    /// Raises
    /// ------
    /// IndexError
    ///     If ``i`` is out of range.
    fn implication_locations<'py>(&self, py: Python<'py>, i: i64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let index = usize::try_from(i)
            .ok()
            .filter(|&i| i < self.n())
            .ok_or_else(|| error::index("i", i, self.n()))?;
        let mut out = vec![0.0; self.m()];
        from_core(self.core.implication_locations(index, &mut out))?;
        Ok(PyArray1::from_vec(py, out))
    }

    /// The constructor arguments that rebuild this design (for pickling and :func:`copy.deepcopy`).
    fn __getnewargs_ex__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        let d = self.core.design();
        let (n, p) = (self.n(), self.p());
        let bases = PyList::empty(py);
        for i in 0..n {
            if let Some(base) = d.rule_base(i) {
                bases.append(GridRuleBase(base.clone()))?;
            }
        }
        let alpha = to_array(py, &[n, p], d.alpha().as_slice().to_vec())?;
        let args = PyTuple::new(py, [bases.into_any(), alpha.into_any()])?;
        let kwargs = PyDict::new(py);
        let gains = d.gains();
        let settings = d.settings();
        kwargs.set_item("riccati", self.riccati(py)?)?;
        kwargs.set_item("shape", Shape(d.shape()))?;
        kwargs.set_item("gain_centres", to_array(py, &[n], gains.centres.as_slice().to_vec())?)?;
        kwargs.set_item("gain_spreads", to_array(py, &[n], gains.spreads.as_slice().to_vec())?)?;
        kwargs.set_item(
            "gain_credits",
            to_array(py, &[n, n], gains.credits.transpose().as_slice().to_vec())?,
        )?;
        kwargs.set_item("bound_centres", settings.bounds.centres)?;
        kwargs.set_item("bound_spreads", settings.bounds.spreads)?;
        kwargs.set_item("bound_credits", settings.bounds.credits)?;
        kwargs.set_item("boundary_layer", settings.bounds.boundary_layer)?;
        kwargs.set_item("deadzone", settings.deadzone)?;
        match settings.supervisor {
            Supervisor::SymmetricPositiveDefinite { delta } => {
                kwargs.set_item("supervisor", "spd")?;
                kwargs.set_item("delta", delta)?;
            }
            Supervisor::General {
                delta_diagonal,
                delta_singular,
            } => {
                kwargs.set_item("supervisor", "general")?;
                kwargs.set_item("delta_diagonal", delta_diagonal)?;
                kwargs.set_item("delta_singular", delta_singular)?;
            }
        }
        let projection = match settings.projection {
            Projection::Componentwise => "componentwise",
            Projection::Radial => "radial",
        };
        kwargs.set_item("projection", projection)?;
        kwargs.set_item("symmetric", settings.symmetric)?;
        kwargs.set_item("adapt_spreads", settings.adapt_spreads)?;
        for (key, value) in self.parameters(py)?.iter() {
            kwargs.set_item(key, value)?;
        }
        Ok((args, kwargs))
    }

    /// The learned state: parameters, counters and whether adaptation is frozen.
    fn __getstate__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let state = self.parameters(py)?;
        state.set_item("counters", self.counters(py)?)?;
        state.set_item("frozen", self.frozen())?;
        Ok(state)
    }

    /// Restores what :meth:`__getstate__` saved, bit for bit.
    fn __setstate__(&mut self, state: &Bound<'_, PyDict>) -> PyResult<()> {
        let item = |key: &str| {
            state
                .get_item(key)?
                .ok_or_else(|| error::design(format!("the pickled controller state lacks `{key}`")))
        };
        self.set_parameters(Some(&item("theta_c")?), Some(&item("theta_a")?), Some(&item("omega")?))?;
        let counters = item("counters")?;
        let count = |key: &str| -> PyResult<u64> { counters.get_item(key)?.extract() };
        self.core.set_counters(Counters {
            steps: count("steps")?,
            adaptations: count("adaptations")?,
            deadzone: count("deadzone")?,
            supervisor_interventions: count("supervisor_interventions")?,
            projections: count("projections")?,
        });
        self.core.freeze(item("frozen")?.extract()?);
        Ok(())
    }

    fn __repr__(&self) -> String {
        let s = self.core.design().settings();
        format!(
            "Controller(n={}, p={}, m={}, symmetric={}, deadzone={:?}, frozen={})",
            self.n(),
            self.p(),
            self.m(),
            py_bool(s.symmetric),
            s.deadzone,
            py_bool(self.frozen())
        )
    }
}

impl Controller {
    /// Copies `x` and `reference` into the step buffers, checking their shapes.
    fn load(&mut self, x: &Bound<'_, PyAny>, reference: &Bound<'_, PyAny>) -> PyResult<()> {
        let (n, p) = (self.x.ncols(), self.x.nrows());
        read_into(
            x,
            "x",
            |s| s == [n * p] || s == [n, p],
            || format!("({},) or ({n}, {p})", n * p),
            self.x.as_mut_slice(),
        )?;
        read_into(
            reference,
            "reference",
            |s| s == [n, p + 1],
            || format!("({n}, {})", p + 1),
            &mut self.reference_rows,
        )?;
        fill_reference(&self.reference_rows, p, &mut self.reference);
        Ok(())
    }
}

/// Row `i` of `values` (C order, `(n, p+1)`) is `(y_id, …, y_id^(p))`.
fn fill_reference(values: &[f64], p: usize, out: &mut Reference<f64, Dyn, Dyn>) {
    for ((row, mut column), feedforward) in values
        .chunks_exact(p + 1)
        .zip(out.trajectory.column_iter_mut())
        .zip(out.feedforward.iter_mut())
    {
        let (trajectory, last) = row.split_at(p);
        column.copy_from_slice(trajectory);
        *feedforward = last.first().copied().unwrap_or(f64::NAN);
    }
}

/// The weights `Q_i`: a float (`q I`), one `(p, p)` matrix for all, or `(n, p, p)`.
fn q_matrices(q: &Bound<'_, PyAny>, n: usize, p: usize) -> PyResult<Vec<DMatrix<f64>>> {
    if !q.is_instance_of::<numpy::PyUntypedArray>()
        && let Ok(value) = q.extract::<f64>()
    {
        return Ok(vec![DMatrix::identity(p, p) * value; n]);
    }
    let (shape, values) = crate::convert::read_any(q, "q")?;
    match *shape {
        [] => Ok(vec![
            DMatrix::identity(p, p)
                * values.first().copied().unwrap_or(f64::NAN);
            n
        ]),
        [a, b] if a == p && b == p => Ok(vec![row_major(p, p, &values); n]),
        [k, a, b] if k == n && a == p && b == p => Ok(values.chunks_exact(p * p).map(|c| row_major(p, p, c)).collect()),
        _ => Err(error::dimension(
            "q",
            &shape,
            &format!("a float, ({p}, {p}) or ({n}, {p}, {p})"),
        )),
    }
}

/// Credits ω_ii = 1 and ω_ij = 0 off the diagonal, `(n, n, m)` in C order.
fn unit_credits(n: usize, m: usize) -> Vec<f64> {
    (0..n * n)
        .flat_map(|k| {
            let value = if k / n == k % n { 1.0 } else { 0.0 };
            std::iter::repeat_n(value, m)
        })
        .collect()
}

impl Controller {
    /// The controller wrapping `core`, with its step buffers.
    pub(crate) fn from_core(core: CoreController) -> Self {
        let (n, p) = (core.design().subsystems(), core.design().order());
        Self {
            core,
            x: DMatrix::zeros(p, n),
            reference_rows: vec![0.0; n * (p + 1)],
            reference: Reference {
                trajectory: DMatrix::zeros(p, n),
                feedforward: DVector::zeros(n),
            },
        }
    }

    /// The nfcore controller.
    pub(crate) fn core(&self) -> &CoreController {
        &self.core
    }

    /// The nfcore controller, to run in a native loop.
    pub(crate) fn core_mut(&mut self) -> &mut CoreController {
        &mut self.core
    }
}
