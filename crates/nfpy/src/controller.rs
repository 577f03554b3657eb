//! The adaptive controller, mirroring `nfcore::controller`: built from a [`Design`] and [`Parameters`], stepped
//! through preallocated buffers; at fixed sizes for the common shapes and runtime sizes otherwise
//! (`sized.rs`).
//!
//! One controller may be shared by Python threads: a mutex serialises its calls, and a thread waiting for it
//! waits without the GIL. A large controller's step runs without the GIL, so controllers in different threads
//! step in parallel.

use std::sync::{Mutex, MutexGuard, TryLockError};

use nalgebra::{DMatrix, DVector, Dyn};
use nfcore::{Counters, Hold, Reference, Saturation};
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple};

use crate::convert::{self, choice, flag, instance, read_into, real, to_array};
use crate::design::{Design, Keys};
use crate::error::{self, from_core, from_core_named};
use crate::parameters::Parameters;

use crate::sized::{self, Core, DynDesign, DynParameters, Summary};

/// Rules × subsystems from which a step releases the GIL. Handing it over and back costs about 50 ns a call
/// (measured from Python: the pendulum's frozen step 771 → 824 ns); below this the step is too short to gain.
const DETACH_MIN_WORK: usize = 32;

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
/// saturated : int
///     How many inputs were at their ``input_limits``; 0 without limits and for a held control.
/// measured : bool
///     Whether the step had a measurement; ``False`` when it held the control on a missing one (``on_missing``):
///     then nothing adapted, and ``sigma`` and ``lyapunov`` are those of the last measured step.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> from neurofuzzy import Controller, Design, GridRuleBase, Membership
/// >>> base = GridRuleBase([0], [[Membership.gaussian(0.0, 1.0)]])
/// >>> d = Design(base, [[10.0, 100.0]], gain_centres=1.0, gain_spreads=1.0, gain_credits=1.0,
/// ...            bound_centres=10.0, bound_spreads=1.0, bound_credits=2.0, deadzone=0.0)
/// >>> result = Controller(d).step(np.zeros(2), np.zeros((1, 3)), 1e-3)
/// >>> result.u.tolist(), result.adapted
/// ([0.0], False)
#[pyclass(module = "neurofuzzy", frozen)]
pub struct StepResult {
    /// `u` and σ as computed; their arrays are made when first read (most loops read only `u`, many nothing).
    outputs: Outputs,
    u: PyOnceLock<Py<PyArray1<f64>>>,
    sigma: PyOnceLock<Py<PyArray1<f64>>>,
    #[pyo3(get)]
    in_deadzone: bool,
    #[pyo3(get)]
    adapted: bool,
    #[pyo3(get)]
    projected: usize,
    #[pyo3(get)]
    supervisor_raised: usize,
    #[pyo3(get)]
    coupling_scale: f64,
    #[pyo3(get)]
    supervised: bool,
    #[pyo3(get)]
    lyapunov: f64,
    #[pyo3(get)]
    saturated: usize,
    #[pyo3(get)]
    measured: bool,
}

/// Subsystems whose `u` and σ a [`StepResult`] holds without allocating.
const INLINE: usize = 4;

/// The `u` and σ of a step, `u` first.
enum Outputs {
    Inline { n: usize, values: [f64; 2 * INLINE] },
    Heap(Vec<f64>),
}

impl Outputs {
    fn new(u: &[f64], sigma: &[f64]) -> Self {
        let n = u.len();
        if n <= INLINE && sigma.len() == n {
            let mut values = [0.0; 2 * INLINE];
            values.iter_mut().zip(u.iter().chain(sigma)).for_each(|(v, &x)| *v = x);
            Self::Inline { n, values }
        } else {
            Self::Heap(u.iter().chain(sigma).copied().collect())
        }
    }

    /// `(u, σ)`.
    fn split(&self) -> (&[f64], &[f64]) {
        match self {
            Self::Inline { n, values } => {
                let (u, rest) = values.split_at(*n);
                (u, rest.get(..*n).unwrap_or(&[]))
            }
            Self::Heap(values) => values.split_at(values.len() / 2),
        }
    }
}

impl StepResult {
    fn new(u: &[f64], sigma: &[f64], summary: &Summary) -> Self {
        Self {
            outputs: Outputs::new(u, sigma),
            u: PyOnceLock::new(),
            sigma: PyOnceLock::new(),
            in_deadzone: summary.in_deadzone,
            adapted: summary.adapted,
            projected: summary.projected,
            supervisor_raised: summary.supervisor_raised,
            coupling_scale: summary.coupling_scale,
            supervised: summary.supervised,
            lyapunov: summary.lyapunov,
            saturated: summary.saturated,
            measured: summary.measured,
        }
    }
}

#[pymethods]
impl StepResult {
    /// The control of (32), shape ``(n,)``: the same array at every read.
    #[getter]
    fn u(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.u
            .get_or_init(py, || PyArray1::from_slice(py, self.outputs.split().0).unbind())
            .clone_ref(py)
    }

    /// The adaptation errors, shape ``(n,)``: the same array at every read.
    #[getter]
    fn sigma(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.sigma
            .get_or_init(py, || PyArray1::from_slice(py, self.outputs.split().1).unbind())
            .clone_ref(py)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "StepResult(u={}, sigma={}, in_deadzone={}, adapted={}, projected={}, supervisor_raised={}, \
             coupling_scale={:?}, supervised={}, lyapunov={:?}, saturated={}, measured={})",
            self.u(py).bind(py).repr()?,
            self.sigma(py).bind(py).repr()?,
            py_bool(self.in_deadzone),
            py_bool(self.adapted),
            self.projected,
            self.supervisor_raised,
            self.coupling_scale,
            py_bool(self.supervised),
            self.lyapunov,
            self.saturated,
            py_bool(self.measured)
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
/// design : Design
///     What is chosen once: rule bases, ``alpha``, ``P``, gains, bounds, deadzone, supervisor.
/// parameters : Parameters, optional
///     The learned parameters to start from; default :meth:`Parameters.initial` of the design.
///
/// Raises
/// ------
/// DimensionError
///     If ``parameters`` does not have the design's sizes.
/// DesignError
///     If a parameter lies outside the box ``M`` widened by ``eps*``, or the credits are not symmetric in the
///     symmetric variant.
/// TypeError
///     If ``design`` is not a Design or ``parameters`` not Parameters.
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
/// A controller is safe to share between threads: its calls are serialised.
///
/// The paper's two shapes and small grids (``n <= 2``, ``p <= 3``, rule bases of two inputs with 3, 5 or 7 labels
/// each, or four with 4) run at sizes fixed when the package was compiled, any other shape at sizes chosen at run
/// time: the results are the same to the bit, the fixed sizes are faster.
///
/// Examples
/// --------
/// >>> from neurofuzzy import Controller, Design, GridRuleBase, Membership, Parameters
/// >>> base = GridRuleBase([0, 1], [[Membership.gaussian(-1.0, 1.0), Membership.gaussian(1.0, 1.0)]] * 2)
/// >>> d = Design(base, [[10.0, 100.0]], gain_centres=50.0, gain_spreads=100.0, gain_credits=1.0,
/// ...            bound_centres=15.0, bound_spreads=6.0, bound_credits=2.0, deadzone=0.0)
/// >>> c = Controller(d)
/// >>> c.subsystems, c.order, c.rules
/// (1, 2, 4)
/// >>> result = c.step([0.1, 0.0], [[0.0, 0.0, 0.0]], 1e-3)
/// >>> result.adapted, round(float(result.u[0]), 3)
/// (True, -1.0)
/// >>> c.parameters == Parameters.initial(d)
/// False
#[pyclass(module = "neurofuzzy", frozen)]
pub struct Controller {
    design: Py<Design>,
    /// Whether a step releases the GIL.
    detach: bool,
    inner: Mutex<Inner>,
}

/// The controller's mutable part, behind the mutex.
struct Inner {
    core: Box<dyn Core>,
    /// The state buffer of the next call: column `i` is `x_i`.
    x: DMatrix<f64>,
    /// The reference of the next call as read, `(n, p+1)` in C order.
    reference_rows: Vec<f64>,
    /// The reference buffer of the next call.
    reference: Reference<f64, Dyn, Dyn>,
    /// The inputs of the last call that succeeded (their firing strengths are the controller's), if any.
    last_x: DMatrix<f64>,
    last_reference_rows: Vec<f64>,
    has_last: bool,
    /// The input limits of the next call, if it has any.
    limits: DVector<f64>,
}

/// The saturation policies by their Python names.
const SATURATIONS: [(&str, Saturation); 3] = [
    ("regressor", Saturation::Regressor),
    ("pause_channel", Saturation::PauseChannel),
    ("pause_all", Saturation::PauseAll),
];

/// The holds of a missing measurement by their Python names.
const HOLDS: [(&str, Hold); 2] = [("last", Hold::Last), ("zero", Hold::Zero)];

/// The options of a step besides the limits' values (which [`Inner::load_limits`] reads into the buffer).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Options {
    limited: bool,
    saturation: Saturation,
    on_missing: Option<Hold>,
}

impl Options {
    /// The keyword arguments of a step, read before the controller is locked; `None` takes nfcore's default.
    fn read(
        input_limits: Option<&Bound<'_, PyAny>>,
        saturation: Option<&Bound<'_, PyAny>>,
        on_missing: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        Ok(Self {
            limited: input_limits.is_some(),
            saturation: saturation.map_or(Ok(Saturation::default()), |x| named(x, "saturation", &SATURATIONS))?,
            on_missing: on_missing.map(|x| named(x, "on_missing", &HOLDS)).transpose()?,
        })
    }
}

/// The value `x` names in `table` (a `TypeError` for a non-string, a design error listing the names otherwise).
fn named<T: Copy>(x: &Bound<'_, PyAny>, name: &str, table: &[(&'static str, T)]) -> PyResult<T> {
    let names: Vec<&str> = table.iter().map(|&(key, _)| key).collect();
    let chosen = choice(x, name, &names)?;
    table
        .iter()
        .find(|&&(key, _)| key == chosen)
        .map(|&(_, value)| value)
        .ok_or_else(|| error::design(format!("`{name}` must be one of {names:?}")))
}

/// Checks input limits as nfcore's step does (each `> 0`, `+inf` for none), saying which one is wrong.
fn check_limits(limits: &[f64]) -> PyResult<()> {
    const ALLOWED: &str = "each limit must be > 0, inf for none";
    for (i, &limit) in limits.iter().enumerate() {
        if limit.is_nan() {
            return Err(error::not_a_number(
                "input_limits",
                &format!("NaN for subsystem {i} ({ALLOWED})"),
            ));
        }
        if limit <= 0.0 {
            return Err(error::design(format!(
                "`input_limits` = {limit:?} for subsystem {i} is not allowed: {ALLOWED}"
            )));
        }
    }
    Ok(())
}

impl Inner {
    fn new(core: Box<dyn Core>, n: usize, p: usize) -> Self {
        Self {
            core,
            x: DMatrix::zeros(p, n),
            reference_rows: vec![0.0; n * (p + 1)],
            reference: Reference {
                trajectory: DMatrix::zeros(p, n),
                feedforward: DVector::zeros(n),
            },
            last_x: DMatrix::zeros(p, n),
            last_reference_rows: vec![0.0; n * (p + 1)],
            has_last: false,
            limits: DVector::zeros(n),
        }
    }

    /// Copies and checks the input limits of the next call.
    fn load_limits(&mut self, input_limits: &Bound<'_, PyAny>) -> PyResult<()> {
        let n = self.limits.len();
        read_into(
            input_limits,
            "input_limits",
            |s| s == [n],
            || format!("({n},)"),
            self.limits.as_mut_slice(),
        )?;
        check_limits(self.limits.as_slice())
    }

    /// Copies `x` and `reference` into the buffers of the next call, checking their shapes.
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

    /// Remembers the inputs just used, after a call succeeded.
    fn succeeded(&mut self) {
        self.last_x.copy_from(&self.x);
        self.last_reference_rows.copy_from_slice(&self.reference_rows);
        self.has_last = true;
    }

    /// One step on the loaded inputs (and limits, with `options.limited`).
    fn step(&mut self, dt: f64, options: Options) -> nfcore::Result<Summary> {
        let summary = self.core.step(
            &self.x,
            &self.reference,
            dt,
            options.limited.then_some(&self.limits),
            options.saturation,
            options.on_missing,
        )?;
        // A held step computed nothing: the firing strengths are still those of the last measured inputs.
        if summary.measured {
            self.succeeded();
        }
        Ok(summary)
    }

    /// The control on the loaded inputs, without adapting.
    fn evaluate(&mut self) -> nfcore::Result<()> {
        self.core.evaluate(&self.x, &self.reference)?;
        self.succeeded();
        Ok(())
    }
}

#[pymethods]
impl Controller {
    #[new]
    #[pyo3(signature = (design, parameters = None))]
    fn new(design: &Bound<'_, PyAny>, parameters: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        Self::sized_from(design, parameters, sized::core)
    }

    /// The design.
    #[getter]
    fn design(&self, py: Python<'_>) -> Py<Design> {
        self.design.clone_ref(py)
    }

    /// The number of subsystems ``n``.
    #[getter]
    fn subsystems(&self) -> usize {
        self.design.get().0.subsystems()
    }

    /// The order ``p`` (relative degree).
    #[getter]
    fn order(&self) -> usize {
        self.design.get().0.order()
    }

    /// The number of rules ``m`` of each rule base.
    #[getter]
    fn rules(&self) -> usize {
        self.design.get().0.rules()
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
    /// input_limits : array_like, optional
    ///     The actuator's limits ``|u_i| <= input_limits[i]``, shape ``(n,)``, each ``> 0`` (``inf`` for none):
    ///     the step returns ``u`` limited to them, and the regressor of (34) uses the limited input. Default
    ///     None: no limits (the paper's step).
    /// saturation : {"regressor", "pause_channel", "pause_all"}, optional
    ///     How the update treats an input at its limit (used only with ``input_limits``): ``"regressor"``
    ///     only uses the limited input, ``"pause_channel"`` also pauses the update of the subsystem whose own
    ///     input is at its limit, ``"pause_all"`` pauses the whole update while any input is. Default None:
    ///     ``"pause_channel"``, the core's default.
    /// on_missing : {"last", "zero"}, optional
    ///     What a measurement with a NaN entry means: missing, and the step holds the control (``"last"``: the
    ///     last one, within this step's ``input_limits``; ``"zero"``: ``u = 0``) and adapts nothing. Default None:
    ///     a NaN in ``x`` is an error.
    ///
    /// Returns
    /// -------
    /// StepResult
    ///
    /// Raises
    /// ------
    /// DimensionError
    ///     If ``x``, ``reference`` or ``input_limits`` has the wrong shape.
    /// NonFiniteError
    ///     If an input is NaN or infinite (NaN in ``x`` is allowed with ``on_missing``, infinity in
    ///     ``input_limits``), or the step's arithmetic overflows (the message names the quantity).
    /// DesignError
    ///     If ``dt <= 0``, an input limit is ``<= 0``, or ``saturation`` or ``on_missing`` is not one of its
    ///     names.
    /// SingularError
    ///     If the supervised estimate of ``G`` could not be solved.
    /// TypeError
    ///     If an argument is not numeric (``dt`` must be a float or int, not a bool), or ``saturation`` or
    ///     ``on_missing`` is not a string.
    ///
    /// Notes
    /// -----
    /// On error no parameter, counter or buffer changes.
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np
    /// >>> from neurofuzzy import Controller, Design, GridRuleBase, Membership
    /// >>> base = GridRuleBase([0], [[Membership.gaussian(-1.0, 1.0), Membership.gaussian(1.0, 1.0)]])
    /// >>> c = Controller(Design(base, [[10.0, 100.0]], gain_centres=50.0, gain_spreads=1.0, gain_credits=1.0,
    /// ...                       bound_centres=15.0, bound_spreads=6.0, bound_credits=2.0, deadzone=0.0))
    /// >>> limited = c.step([0.1, 0.0], [[0.0, 0.0, 0.0]], 1e-3, input_limits=[0.5])
    /// >>> limited.u.tolist(), limited.saturated
    /// ([-0.5], 1)
    /// >>> held = c.step([np.nan, np.nan], [[0.0, 0.0, 0.0]], 1e-3, on_missing="last")
    /// >>> held.u.tolist(), held.measured, held.adapted
    /// ([-0.5], False, False)
    #[pyo3(signature = (x, reference, dt, *, input_limits = None, saturation = None, on_missing = None))]
    #[allow(clippy::too_many_arguments)]
    fn step(
        &self,
        py: Python<'_>,
        x: &Bound<'_, PyAny>,
        reference: &Bound<'_, PyAny>,
        dt: &Bound<'_, PyAny>,
        input_limits: Option<&Bound<'_, PyAny>>,
        saturation: Option<&Bound<'_, PyAny>>,
        on_missing: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<StepResult> {
        let dt = real(dt, "dt")?;
        let options = Options::read(input_limits, saturation, on_missing)?;
        let mut guard = self.lock(py);
        let inner = &mut *guard;
        let summary = self.run_step(py, inner, x, reference, dt, input_limits, options)?;
        Ok(StepResult::new(inner.core.control(), inner.core.sigma(), &summary))
    }

    /// One control step, as :meth:`step`, writing ``u`` into ``out`` instead of returning a :class:`StepResult`:
    /// the loop's fast path (no array or result object is created).
    ///
    /// Parameters
    /// ----------
    /// out : numpy.ndarray
    ///     A writeable, C-contiguous float64 array of shape ``(n,)`` that receives ``u``.
    /// x : array_like
    ///     The state, shape ``(n*p,)`` or ``(n, p)``.
    /// reference : array_like
    ///     Shape ``(n, p+1)``.
    /// dt : float
    ///     The control period, ``> 0``.
    /// input_limits : array_like, optional
    ///     As :meth:`step`: the actuator's limits, shape ``(n,)``.
    /// saturation : {"regressor", "pause_channel", "pause_all"}, optional
    ///     As :meth:`step`.
    /// on_missing : {"last", "zero"}, optional
    ///     As :meth:`step`.
    ///
    /// Raises
    /// ------
    /// DimensionError
    ///     If ``out``, ``x``, ``reference`` or ``input_limits`` has the wrong shape.
    /// TypeError
    ///     If ``out`` is not a writeable C-contiguous float64 array, or an argument is not numeric.
    /// NonFiniteError, DesignError, SingularError
    ///     As :meth:`step`.
    ///
    /// Notes
    /// -----
    /// ``out`` and the options are checked before the step; on error neither ``out`` nor the controller changes.
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np
    /// >>> from neurofuzzy import Controller, Design, GridRuleBase, Membership
    /// >>> base = GridRuleBase([0], [[Membership.gaussian(-1.0, 1.0), Membership.gaussian(1.0, 1.0)]])
    /// >>> c = Controller(Design(base, [[10.0, 100.0]], gain_centres=50.0, gain_spreads=1.0, gain_credits=1.0,
    /// ...                       bound_centres=15.0, bound_spreads=6.0, bound_credits=2.0, deadzone=0.0))
    /// >>> u = np.empty(1)
    /// >>> c.step_into(u, [0.1, 0.0], [[0.0, 0.0, 0.0]], 1e-3)
    /// >>> u.tolist()
    /// [-1.0]
    #[pyo3(signature = (out, x, reference, dt, *, input_limits = None, saturation = None, on_missing = None))]
    #[allow(clippy::too_many_arguments)]
    fn step_into(
        &self,
        py: Python<'_>,
        out: &Bound<'_, PyAny>,
        x: &Bound<'_, PyAny>,
        reference: &Bound<'_, PyAny>,
        dt: &Bound<'_, PyAny>,
        input_limits: Option<&Bound<'_, PyAny>>,
        saturation: Option<&Bound<'_, PyAny>>,
        on_missing: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let dt = real(dt, "dt")?;
        let options = Options::read(input_limits, saturation, on_missing)?;
        let n = self.subsystems();
        let out = out
            .cast::<PyArray1<f64>>()
            .map_err(|_| convert::wrong_type("out", "a 1-D float64 numpy array", out))?;
        let mut out = out
            .try_readwrite()
            .map_err(|_| convert::wrong_type("out", "a writeable float64 array", out.as_any()))?;
        let target = out
            .as_slice_mut()
            .map_err(|_| pyo3::exceptions::PyTypeError::new_err("`out` must be C-contiguous"))?;
        if target.len() != n {
            return Err(crate::error::dimension("out", &[target.len()], &format!("({n},)")));
        }
        let mut guard = self.lock(py);
        let inner = &mut *guard;
        self.run_step(py, inner, x, reference, dt, input_limits, options)?;
        target.copy_from_slice(inner.core.control());
        Ok(())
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
    ///     If an input is NaN or infinite, or the arithmetic overflows.
    /// SingularError
    ///     If the supervised estimate of ``G`` could not be solved.
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        reference: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut guard = self.lock(py);
        let inner = &mut *guard;
        inner.load(x, reference)?;
        let outcome = if self.detach {
            py.detach(|| inner.evaluate())
        } else {
            inner.evaluate()
        };
        from_core(outcome)?;
        Ok(PyArray1::from_slice(py, inner.core.control()))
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
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        reference: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mut guard = self.lock(py);
        let inner = &mut *guard;
        inner.load(x, reference)?;
        // The firing strengths stay those of the last step (nfcore's cascade changes nothing a caller reads), so
        // the saved inputs stay its inputs.
        let cascade = from_core(inner.core.cascade(&inner.x, &inner.reference))?;
        let n = cascade.u.len();
        let dict = PyDict::new(py);
        let square = |m: Vec<f64>| to_array(py, &[n, n], m);
        let vector = |v: Vec<f64>| to_array(py, &[n], v);
        dict.set_item("d", square(cascade.d)?)?;
        dict.set_item("c", square(cascade.c)?)?;
        dict.set_item("u0", vector(cascade.u0)?)?;
        dict.set_item("w", cascade.w.map(square).transpose()?)?;
        dict.set_item("cascade_u", cascade.cascade_u.map(vector).transpose()?)?;
        dict.set_item("u", vector(cascade.u)?)?;
        Ok(dict)
    }

    /// A copy of the learned parameters.
    #[getter]
    fn parameters(&self, py: Python<'_>) -> Parameters {
        Parameters(self.lock(py).core.parameters())
    }

    /// Replaces the learned parameters whole (a checkpoint restore).
    ///
    /// Parameters
    /// ----------
    /// parameters : Parameters
    ///     With the design's sizes; every component inside the box ``M`` widened by ``eps*``; credits symmetric
    ///     in the symmetric variant. :meth:`Parameters.replace` changes some blocks of :attr:`parameters`.
    ///
    /// Raises
    /// ------
    /// DimensionError
    ///     If the sizes differ from the design's.
    /// DesignError
    ///     If a component lies outside the box, or the credits are not symmetric in the symmetric variant.
    /// TypeError
    ///     If ``parameters`` is not Parameters.
    ///
    /// Notes
    /// -----
    /// The new parameters are validated whole: on error nothing changes.
    fn set_parameters(&self, py: Python<'_>, parameters: &Bound<'_, PyAny>) -> PyResult<()> {
        let parameters = instance::<Parameters>(parameters, "parameters")?;
        from_core_named(self.lock(py).core.set_parameters(parameters.0), "parameters")
    }

    /// The Euclidean norms of ``theta_c_i``, ``theta_a_i`` and ``(omega_i1, ..., omega_in)`` per subsystem.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Shape ``(n, 3)``.
    fn parameter_norms<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.subsystems();
        let guard = self.lock(py);
        let values = (0..n)
            .flat_map(|i| {
                let (c, a, w) = guard.core.norms(i).unwrap_or((f64::NAN, f64::NAN, f64::NAN));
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
    ///
    /// Raises
    /// ------
    /// TypeError
    ///     If ``frozen`` is not a bool.
    #[pyo3(signature = (frozen = None), text_signature = "(self, frozen=True)")]
    fn freeze(&self, py: Python<'_>, frozen: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let frozen = convert::flag_or(frozen, "frozen", true)?;
        self.lock(py).core.freeze(frozen);
        Ok(())
    }

    /// Whether adaptation is frozen.
    #[getter]
    fn frozen(&self, py: Python<'_>) -> bool {
        self.lock(py).core.frozen()
    }

    /// Running totals since construction or the last :meth:`reset_counters`.
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``steps``, ``adaptations``, ``deadzone`` (steps inside it), ``supervisor_interventions``,
    ///     ``projections`` (components projected, summed over steps), ``saturated`` (steps with an input at its
    ///     limit) and ``missing`` (steps that held the control on a missing measurement), all int.
    fn counters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.lock(py).core.counters();
        let dict = PyDict::new(py);
        for (key, value) in counter_items(&c) {
            dict.set_item(key, value)?;
        }
        Ok(dict)
    }

    /// Zeroes the running totals.
    fn reset_counters(&self, py: Python<'_>) {
        self.lock(py).core.reset_counters();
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
    /// TypeError
    ///     If ``i`` is not an int.
    fn strengths<'py>(&self, py: Python<'py>, i: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let i = self.subsystem(i)?;
        let guard = self.lock(py);
        let a = guard.core.strengths(i).unwrap_or(&[]);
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
    /// TypeError
    ///     If ``i`` is not an int.
    fn implication_locations<'py>(
        &self,
        py: Python<'py>,
        i: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let i = self.subsystem(i)?;
        let mut out = vec![0.0; self.rules()];
        from_core(self.lock(py).core.implication_locations(i, &mut out))?;
        Ok(PyArray1::from_vec(py, out))
    }

    /// The learned state: ``parameters``, ``counters``, ``frozen``, the inputs ``x`` and ``reference`` of
    /// the last successful call (``None`` before the first), whose firing strengths the controller holds, and
    /// the last step's ``u`` (the control a held step returns), ``sigma`` and ``lyapunov``.
    fn __getstate__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let guard = self.lock(py);
        let state = PyDict::new(py);
        state.set_item("parameters", Parameters(guard.core.parameters()))?;
        let counters = PyDict::new(py);
        for (key, value) in counter_items(&guard.core.counters()) {
            counters.set_item(key, value)?;
        }
        state.set_item("counters", counters)?;
        state.set_item("frozen", guard.core.frozen())?;
        if guard.has_last {
            let (n, p) = (self.subsystems(), self.order());
            state.set_item("x", guard.last_x.as_slice().to_vec())?;
            state.set_item(
                "reference",
                to_array(py, &[n, p + 1], guard.last_reference_rows.clone())?.call_method0("tolist")?,
            )?;
        } else {
            state.set_item("x", py.None())?;
            state.set_item("reference", py.None())?;
        }
        state.set_item("u", guard.core.control().to_vec())?;
        state.set_item("sigma", guard.core.sigma().to_vec())?;
        state.set_item("lyapunov", guard.core.lyapunov())?;
        Ok(state)
    }

    /// Restores what :meth:`__getstate__` saved, bit for bit, or nothing at all.
    ///
    /// A state saved before ``u``, ``sigma``, ``lyapunov`` and the counters ``saturated`` and ``missing`` were
    /// saved restores without them: the counters as 0, the control as evaluated at the saved inputs.
    ///
    /// Raises
    /// ------
    /// DesignError
    ///     If a key is missing or unknown, a counter is not a non-negative int, only some of ``u``, ``sigma``
    ///     and ``lyapunov`` are given, or ``lyapunov < 0``.
    /// DimensionError, NonFiniteError
    ///     If the parameters, inputs or last step's values do not fit the design.
    fn __setstate__(&self, py: Python<'_>, state: &Bound<'_, PyAny>) -> PyResult<()> {
        let keys = Keys::with_optional(
            state,
            "state.",
            &["parameters", "counters", "frozen", "x", "reference"],
            &OBSERVABLES,
        )?;
        let parameters = instance::<Parameters>(&keys.get("parameters")?, "state.parameters")?;
        let names = COUNTERS.map(|(key, _)| key);
        let (older, newer) = names.split_at(names.len() - NEWER_COUNTERS);
        let counts = Keys::with_optional(&keys.get("counters")?, "state.counters.", older, newer)?;
        let mut values = [0_u64; 7];
        for (value, key) in values.iter_mut().zip(names) {
            if counts.has(key) {
                *value = convert::integer(&counts.get(key)?, &format!("state.counters.{key}"), 0, usize::MAX)? as u64;
            }
        }
        let [
            steps,
            adaptations,
            deadzone,
            supervisor_interventions,
            projections,
            saturated,
            missing,
        ] = values;
        let counters = Counters {
            steps,
            adaptations,
            deadzone,
            supervisor_interventions,
            projections,
            saturated,
            missing,
        };
        let observables = self.observables(&keys)?;
        let frozen = flag(&keys.get("frozen")?, "state.frozen")?;
        let (x, reference) = (keys.get("x")?, keys.get("reference")?);
        let inputs = !x.is_none();
        let mut guard = self.lock(py);
        let inner = &mut *guard;
        if inputs {
            inner.load(&x, &reference)?;
            convert::finite("state.x", inner.x.as_slice())?;
            convert::finite("state.reference", &inner.reference_rows)?;
        }
        // Everything is read and checked: only the parameters' box check remains, and it changes nothing on error.
        from_core_named(inner.core.set_parameters(parameters.0), "state.parameters")?;
        inner.core.set_counters(counters);
        inner.core.freeze(frozen);
        if inputs {
            // The firing strengths depend on x alone: evaluating at the saved inputs restores them exactly. The
            // control it computes is replaced by the saved one.
            let _ = inner.evaluate();
        }
        if let Some((u, sigma, lyapunov)) = observables {
            // Checked above: this cannot fail.
            from_core_named(inner.core.restore_observables(&u, &sigma, lyapunov), "state")?;
        }
        Ok(())
    }

    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        let py = slf.py();
        let this = slf.get();
        let args = PyTuple::new(py, [this.design.clone_ref(py)])?;
        Ok((py.get_type::<Self>().into_any(), args, this.__getstate__(py)?))
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let d = &self.design.get().0;
        let s = d.settings();
        format!(
            "Controller(subsystems={}, order={}, rules={}, symmetric={}, deadzone={:?}, frozen={})",
            d.subsystems(),
            d.order(),
            d.rules(),
            py_bool(s.symmetric),
            s.deadzone,
            py_bool(self.frozen(py))
        )
    }
}

/// Reads one counter.
type Counter = fn(&Counters) -> u64;

/// The counters by name, in the order of [`Counters`].
const COUNTERS: [(&str, Counter); 7] = [
    ("steps", |c| c.steps),
    ("adaptations", |c| c.adaptations),
    ("deadzone", |c| c.deadzone),
    ("supervisor_interventions", |c| c.supervisor_interventions),
    ("projections", |c| c.projections),
    ("saturated", |c| c.saturated),
    ("missing", |c| c.missing),
];

/// The counters a state saved before `saturated` and `missing` were counted lacks (they restore as 0).
const NEWER_COUNTERS: usize = 2;

/// The last step's observables in a state; a state saved before they were saved lacks all three.
const OBSERVABLES: [&str; 3] = ["u", "sigma", "lyapunov"];

fn counter_items(c: &Counters) -> [(&'static str, u64); 7] {
    COUNTERS.map(|(key, get)| (key, get(c)))
}

impl Controller {
    /// The mutable part; a thread that finds it in use waits for it without holding the GIL.
    fn lock(&self, py: Python<'_>) -> MutexGuard<'_, Inner> {
        loop {
            match self.inner.try_lock() {
                Ok(guard) => return guard,
                // Nothing in a call panics, and every call leaves the state whole on error.
                Err(TryLockError::Poisoned(poisoned)) => return poisoned.into_inner(),
                Err(TryLockError::WouldBlock) => py.detach(|| drop(self.inner.lock())),
            }
        }
    }

    /// Loads the inputs and the limits into the locked `inner` and steps, without the GIL for a large controller.
    #[allow(clippy::too_many_arguments)]
    fn run_step(
        &self,
        py: Python<'_>,
        inner: &mut Inner,
        x: &Bound<'_, PyAny>,
        reference: &Bound<'_, PyAny>,
        dt: f64,
        input_limits: Option<&Bound<'_, PyAny>>,
        options: Options,
    ) -> PyResult<Summary> {
        inner.load(x, reference)?;
        if let Some(limits) = input_limits {
            inner.load_limits(limits)?;
        }
        let outcome = if self.detach {
            py.detach(|| inner.step(dt, options))
        } else {
            inner.step(dt, options)
        };
        from_core(outcome)
    }

    /// The last step's `u`, σ and V of a state, checked (all three or none).
    #[allow(clippy::type_complexity)]
    fn observables(&self, keys: &Keys<'_>) -> PyResult<Option<(Vec<f64>, Vec<f64>, f64)>> {
        let given = OBSERVABLES.iter().filter(|key| keys.has(key)).count();
        if given == 0 {
            return Ok(None);
        }
        if given < OBSERVABLES.len() {
            return Err(error::design(format!(
                "`state` must have all of {OBSERVABLES:?} or none of them"
            )));
        }
        let n = self.subsystems();
        let read = |key: &str| -> PyResult<Vec<f64>> {
            let name = format!("state.{key}");
            let mut out = vec![0.0; n];
            read_into(&keys.get(key)?, &name, |s| s == [n], || format!("({n},)"), &mut out)?;
            convert::finite(&name, &out)?;
            Ok(out)
        };
        let (u, sigma) = (read("u")?, read("sigma")?);
        let lyapunov = real(&keys.get("lyapunov")?, "state.lyapunov")?;
        convert::finite("state.lyapunov", &[lyapunov])?;
        if lyapunov < 0.0 {
            return Err(error::design(format!("`state.lyapunov` = {lyapunov:?} must be >= 0")));
        }
        Ok(Some((u, sigma, lyapunov)))
    }

    /// A subsystem index argument.
    fn subsystem(&self, i: &Bound<'_, PyAny>) -> PyResult<usize> {
        convert::index_in(i, "i", self.subsystems())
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

/// What the paper's setups and the native closed loop (`crate::paper`, `crate::simulation`) need of a controller.
impl Controller {
    /// A controller of `core` (its sizes those of `design`).
    fn with_core(design: Py<Design>, core: Box<dyn Core>) -> Self {
        let d = &design.get().0;
        let work = d.rules().saturating_mul(d.subsystems());
        let (n, p) = (d.subsystems(), d.order());
        Self {
            design,
            detach: work >= DETACH_MIN_WORK,
            inner: Mutex::new(Inner::new(core, n, p)),
        }
    }

    /// The constructors' common part: `design` and `parameters` (the design's initial ones if `None`) checked
    /// and handed to `build`, which chooses the sizes.
    fn sized_from(
        design: &Bound<'_, PyAny>,
        parameters: Option<&Bound<'_, PyAny>>,
        build: fn(&sized::DynDesign, sized::DynParameters) -> nfcore::Result<Box<dyn Core>>,
    ) -> PyResult<Self> {
        let design = design
            .cast::<Design>()
            .map_err(|_| convert::wrong_type("design", "a Design", design))?;
        let core_design = design.get();
        let parameters = match parameters {
            Some(p) => instance::<Parameters>(p, "parameters")?,
            None => Parameters::initial_for(core_design),
        };
        let core = from_core_named(build(&core_design.0, parameters.0), "parameters")?;
        Ok(Self::with_core(design.clone().unbind(), core))
    }

    /// The controller of `design` from `parameters`, frozen or not: for setups built in Rust.
    pub(crate) fn from_parts(
        py: Python<'_>,
        design: DynDesign,
        parameters: DynParameters,
        frozen: bool,
    ) -> PyResult<Self> {
        let mut core = from_core_named(sized::core(&design, parameters), "parameters")?;
        core.freeze(frozen);
        Ok(Self::with_core(Py::new(py, Design(design))?, core))
    }

    /// `(subsystems, order)` of the design.
    pub(crate) fn sizes(&self) -> (usize, usize) {
        let design = &self.design.get().0;
        (design.subsystems(), design.order())
    }

    /// A copy of the nfcore controller.
    pub(crate) fn core_clone(&self, py: Python<'_>) -> Box<dyn Core> {
        self.lock(py).core.boxed_clone()
    }

    /// Runs `f` on the nfcore controller without the GIL, the controller locked meanwhile; the last inputs are
    /// forgotten, as the run replaced them.
    pub(crate) fn with_core_detached<T: Send>(&self, py: Python<'_>, f: impl FnOnce(&mut dyn Core) -> T + Send) -> T {
        let mut inner = self.lock(py);
        let core = &mut *inner.core;
        let out = py.detach(move || f(core));
        inner.has_last = false;
        out
    }
}

/// What the tests need to compare the fixed and runtime sizes.
#[pymethods]
impl Controller {
    /// Whether this controller runs at fixed sizes (an implementation detail, for the tests).
    #[getter]
    fn _fixed_sizes(&self, py: Python<'_>) -> bool {
        self.lock(py).core.fixed()
    }

    /// The controller of ``design`` at runtime sizes whatever its shape (for the tests: the same steps as
    /// ``Controller(design, parameters)``, bit for bit).
    #[staticmethod]
    #[pyo3(signature = (design, parameters = None))]
    fn _runtime_sized(design: &Bound<'_, PyAny>, parameters: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        Self::sized_from(design, parameters, sized::dyn_core)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_policy_and_hold_has_one_name_and_none_is_the_core_default() {
        // A match without a wildcard: a variant added to nfcore fails to compile here until it is named.
        let saturation = |s: Saturation| match s {
            Saturation::Regressor => "regressor",
            Saturation::PauseChannel => "pause_channel",
            Saturation::PauseAll => "pause_all",
        };
        let hold = |h: Hold| match h {
            Hold::Last => "last",
            Hold::Zero => "zero",
        };
        assert!(SATURATIONS.iter().all(|&(name, s)| saturation(s) == name));
        assert!(HOLDS.iter().all(|&(name, h)| hold(h) == name));
        // The docstrings and the stubs say that `saturation=None` is "pause_channel".
        assert_eq!(saturation(Saturation::default()), "pause_channel");
    }

    #[test]
    fn limits_are_positive_or_infinite() {
        assert!(check_limits(&[1.0, f64::INFINITY]).is_ok());
        for bad in [0.0, -1.0, f64::NEG_INFINITY, f64::NAN] {
            assert!(check_limits(&[1.0, bad]).is_err(), "{bad}");
        }
    }
}
