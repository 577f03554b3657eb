//! The closed loop from Python: the faults of a run (`Faults`), their channel for a loop driven from Python
//! (`FaultInjector`), the native loop of the built-in plants with the GIL released (`run_native`), and the
//! statistics of a run (`summarise`). The loop, the faults and the statistics are nfpaper's.

use std::time::Instant;

use nalgebra::SVector;
use nfpaper::faults::{FaultChannel, Faults as CoreFaults, MAX_DELAY};
use nfpaper::runtime::Runtime;
use nfpaper::{Horizon, Ideal, Plants, Statistics, StepFlags, Summary, run_with};
use nfplants::{Perturb, Plant, Reference};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyTuple};

use crate::controller::{Controller, CoreController};
use crate::convert::read_into;
use crate::error::{self, CoreError, from_core};
use crate::plants::{InvertedPendulum, TwoLinkRobot};

/// Most control steps of one run: 1e8 (a day of the robot at 1 ms takes about 3 minutes natively).
pub const MAX_STEPS: u64 = 100_000_000;

/// A per-state or per-input setting: one value for every entry, or one each.
#[derive(Clone, Debug, PartialEq)]
enum PerEntry {
    All(f64),
    Each(Vec<f64>),
}

impl PerEntry {
    /// A float (not a bool) or a sequence of floats, naming `name` when it is neither.
    fn extract(value: &Bound<'_, PyAny>, name: &str, what: &str) -> PyResult<Self> {
        if value.is_instance_of::<PyBool>() {
            return Err(error::design(format!(
                "`{name}` must be a float or a sequence of floats ({what}), got a bool"
            )));
        }
        if let Ok(v) = value.extract::<f64>() {
            return Ok(Self::All(v));
        }
        value.extract::<Vec<f64>>().map(Self::Each).map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(format!(
                "`{name}` must be a float or a sequence of floats ({what}), got {}",
                value.get_type().name().map(|n| n.to_string()).unwrap_or_default()
            ))
        })
    }

    /// The values for `len` entries.
    fn resolve(&self, len: usize) -> Vec<f64> {
        match self {
            Self::All(v) => vec![*v; len],
            Self::Each(values) => values.clone(),
        }
    }

    /// The length it fixes, if it is a list.
    fn len(&self) -> Option<usize> {
        match self {
            Self::All(_) => None,
            Self::Each(values) => Some(values.len()),
        }
    }

    fn to_object<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        match self {
            Self::All(v) => Ok(v.into_pyobject(py)?.into_any()),
            Self::Each(values) => Ok(PyTuple::new(py, values)?.into_any()),
        }
    }

    fn repr(&self) -> String {
        match self {
            Self::All(v) => format!("{v:?}"),
            Self::Each(values) => {
                let items: Vec<String> = values.iter().map(|v| format!("{v:?}")).collect();
                if items.len() == 1 {
                    format!("({},)", items.join(", "))
                } else {
                    format!("({})", items.join(", "))
                }
            }
        }
    }
}

/// Faults and uncertainty in the closed loop, each optional; :func:`~neurofuzzy.simulate.simulate` applies them,
/// seeded by its ``seed``.
///
/// Parameters
/// ----------
/// noise_std : float or sequence of float, optional
///     Standard deviation of the Gaussian measurement noise, for every state entry or one per entry (``>= 0``).
/// quantisation : float or sequence of float, optional
///     Quantisation step of the measurement, ``q round(x / q)``, for every state entry or one per entry
///     (``>= 0``; 0 is none).
/// u_max : float or sequence of float, optional
///     Actuator saturation ``|u_i| <= u_max_i``, for every input or one per input (``> 0``, ``inf`` is none).
/// rate_limit : float or sequence of float, optional
///     Actuator rate limit ``|du_i/dt| <= r_i`` per second, for every input or one per input (``> 0``).
/// delay : int
///     Control periods between measurement and actuation, ``0 <= delay <= 2**20``; the plant receives 0 until
///     the first command arrives. Default 0.
/// dropouts : sequence of (float, float), optional
///     Intervals ``[t_start, t_end)`` in seconds in which the measurement is missing (NaN); the controller is
///     given the last measurement present.
/// payload : (float, float), optional
///     ``(t, factor)``: from ``t`` on the plant carries ``factor`` times its payload mass (the robot's ``m2``,
///     the pendulum's pole mass; a plant of one's own needs a ``with_payload(factor)`` method).
///
/// Raises
/// ------
/// DesignError
///     If a value is out of its range (the message names the field).
/// DimensionError
///     If two per-state (or per-input) lists differ in length.
/// NonFiniteError
///     If a value is NaN (or infinite where a finite value is needed).
///
/// Notes
/// -----
/// Per step ``k``, at ``t_k = k dt``::
///
///     measured   x~_k = Q(x_k + noise_std * n_k),  n_k ~ N(0, I);  NaN inside a dropout
///     actuated   u_applied = rate_limit(clamp(u_(k - delay), -u_max, u_max)),  from rest
///
/// The applied input is what the plant integrates; the summary's ``time_saturated`` counts the steps in which
/// saturation or the rate limit changed it.
///
/// Examples
/// --------
/// >>> from neurofuzzy import Faults
/// >>> Faults(noise_std=0.01, u_max=[60.0, 40.0], delay=2)
/// Faults(noise_std=0.01, u_max=(60.0, 40.0), delay=2)
#[pyclass(module = "neurofuzzy", frozen, eq)]
#[derive(Clone, Debug, PartialEq)]
pub struct Faults {
    noise_std: Option<PerEntry>,
    quantisation: Option<PerEntry>,
    u_max: Option<PerEntry>,
    rate_limit: Option<PerEntry>,
    delay: usize,
    dropouts: Vec<(f64, f64)>,
    payload: Option<(f64, f64)>,
}

impl Faults {
    /// The nfpaper faults for a plant with `states` state entries and `inputs` inputs, validated.
    pub(crate) fn resolve(&self, states: usize, inputs: usize) -> nfcore::Result<CoreFaults<f64>> {
        let resolve = |entry: &Option<PerEntry>, len: usize| entry.as_ref().map(|e| e.resolve(len)).unwrap_or_default();
        let faults = CoreFaults {
            noise_std: resolve(&self.noise_std, states),
            quantisation: resolve(&self.quantisation, states),
            u_max: resolve(&self.u_max, inputs),
            rate_limit: resolve(&self.rate_limit, inputs),
            delay: self.delay,
            dropouts: self.dropouts.clone(),
            payload: self.payload,
        };
        faults.validate(states, inputs)?;
        Ok(faults)
    }

    /// The keyword arguments that rebuild these faults.
    fn kwargs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let kwargs = PyDict::new(py);
        for (name, entry) in self.entries() {
            if let Some(entry) = entry {
                kwargs.set_item(name, entry.to_object(py)?)?;
            }
        }
        if self.delay != 0 {
            kwargs.set_item("delay", self.delay)?;
        }
        if !self.dropouts.is_empty() {
            kwargs.set_item("dropouts", PyTuple::new(py, &self.dropouts)?)?;
        }
        if let Some(payload) = self.payload {
            kwargs.set_item("payload", payload)?;
        }
        Ok(kwargs)
    }

    fn entries(&self) -> [(&'static str, &Option<PerEntry>); 4] {
        [
            ("noise_std", &self.noise_std),
            ("quantisation", &self.quantisation),
            ("u_max", &self.u_max),
            ("rate_limit", &self.rate_limit),
        ]
    }
}

/// The common length of two per-entry lists, or a DimensionError naming the second.
fn common_length(a: &Option<PerEntry>, b: &Option<PerEntry>, name: &str) -> PyResult<usize> {
    let (la, lb) = (a.as_ref().and_then(PerEntry::len), b.as_ref().and_then(PerEntry::len));
    match (la, lb) {
        (Some(x), Some(y)) if x != y => Err(error::dimension(name, &[y], &format!("({x},) like the other list"))),
        (Some(x), _) | (None, Some(x)) => Ok(x),
        (None, None) => Ok(1),
    }
}

#[pymethods]
impl Faults {
    #[new]
    #[pyo3(signature = (*, noise_std = None, quantisation = None, u_max = None, rate_limit = None, delay = None,
                        dropouts = None, payload = None))]
    fn new(
        noise_std: Option<&Bound<'_, PyAny>>,
        quantisation: Option<&Bound<'_, PyAny>>,
        u_max: Option<&Bound<'_, PyAny>>,
        rate_limit: Option<&Bound<'_, PyAny>>,
        delay: Option<&Bound<'_, PyAny>>,
        dropouts: Option<Vec<(f64, f64)>>,
        payload: Option<(f64, f64)>,
    ) -> PyResult<Self> {
        let per_state = "one value for every state entry or one each";
        let per_input = "one value for every input or one each";
        let entry = |value: Option<&Bound<'_, PyAny>>, name: &str, what: &str| {
            value.map(|v| PerEntry::extract(v, name, what)).transpose()
        };
        let delay = match delay {
            None => 0,
            Some(d) if d.is_instance_of::<PyBool>() => {
                return Err(error::design(
                    "`delay` must be an integer number of control periods, got a bool".into(),
                ));
            }
            Some(d) => {
                let value: i64 = d.extract().map_err(|_| {
                    pyo3::exceptions::PyTypeError::new_err("`delay` must be an integer number of control periods")
                })?;
                usize::try_from(value).ok().filter(|&v| v <= MAX_DELAY).ok_or_else(|| {
                    error::design(format!("`delay` = {value} must be in [0, {MAX_DELAY}] control periods"))
                })?
            }
        };
        let faults = Self {
            noise_std: entry(noise_std, "noise_std", per_state)?,
            quantisation: entry(quantisation, "quantisation", per_state)?,
            u_max: entry(u_max, "u_max", per_input)?,
            rate_limit: entry(rate_limit, "rate_limit", per_input)?,
            delay,
            dropouts: dropouts.unwrap_or_default(),
            payload,
        };
        let states = common_length(&faults.noise_std, &faults.quantisation, "quantisation")?;
        let inputs = common_length(&faults.u_max, &faults.rate_limit, "rate_limit")?;
        from_core(faults.resolve(states, inputs))?;
        Ok(faults)
    }

    /// The noise's standard deviation (a float for every entry, a tuple for each), or None.
    #[getter]
    fn noise_std<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.noise_std.as_ref().map(|e| e.to_object(py)).transpose()
    }

    /// The quantisation step, or None.
    #[getter]
    fn quantisation<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.quantisation.as_ref().map(|e| e.to_object(py)).transpose()
    }

    /// The saturation bound ``u_max``, or None.
    #[getter]
    fn u_max<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.u_max.as_ref().map(|e| e.to_object(py)).transpose()
    }

    /// The rate limit per second, or None.
    #[getter]
    fn rate_limit<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.rate_limit.as_ref().map(|e| e.to_object(py)).transpose()
    }

    /// The delay in control periods.
    #[getter]
    fn delay(&self) -> usize {
        self.delay
    }

    /// The dropout intervals ``[(t_start, t_end), ...]``.
    #[getter]
    fn dropouts(&self) -> Vec<(f64, f64)> {
        self.dropouts.clone()
    }

    /// The payload step ``(t, factor)``, or None.
    #[getter]
    fn payload(&self) -> Option<(f64, f64)> {
        self.payload
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let partial = py.import("functools")?.getattr("partial")?;
        let build = partial.call((py.get_type::<Self>(),), Some(&self.kwargs(py)?))?;
        Ok((build, PyTuple::empty(py)))
    }

    fn __repr__(&self) -> String {
        let mut parts: Vec<String> = self
            .entries()
            .into_iter()
            .filter_map(|(name, entry)| entry.as_ref().map(|e| format!("{name}={}", e.repr())))
            .collect();
        if self.delay != 0 {
            parts.push(format!("delay={}", self.delay));
        }
        if !self.dropouts.is_empty() {
            let items: Vec<String> = self.dropouts.iter().map(|(a, b)| format!("({a:?}, {b:?})")).collect();
            parts.push(format!("dropouts=[{}]", items.join(", ")));
        }
        if let Some((t, f)) = self.payload {
            parts.push(format!("payload=({t:?}, {f:?})"));
        }
        format!("Faults({})", parts.join(", "))
    }
}

/// A seed argument: an integer in `[0, 2**64)`.
fn seed_of(seed: &Bound<'_, PyAny>) -> PyResult<u64> {
    if seed.is_instance_of::<PyBool>() {
        return Err(error::design(
            "`seed` must be an integer in [0, 2**64), got a bool".into(),
        ));
    }
    seed.extract::<u64>()
        .map_err(|_| error::design(format!("`seed` = {} must be an integer in [0, 2**64)", seed)))
}

/// The faults of a loop driven from Python, step by step: what the sensor gives and what the actuator applies.
///
/// Parameters
/// ----------
/// faults : Faults or None
///     The faults (None: none).
/// states : int
///     State entries of the plant.
/// inputs : int
///     Inputs of the plant.
/// dt : float
///     The control period, s.
/// seed : int
///     Seed of the measurement noise.
///
/// Raises
/// ------
/// DimensionError
///     If a per-state or per-input list of ``faults`` does not fit the plant.
#[pyclass(module = "neurofuzzy")]
pub struct FaultInjector {
    channel: FaultChannel<f64>,
    states: usize,
    inputs: usize,
    x: Vec<f64>,
}

#[pymethods]
impl FaultInjector {
    #[new]
    fn new(
        faults: Option<PyRef<'_, Faults>>,
        states: usize,
        inputs: usize,
        dt: f64,
        seed: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let core = match faults {
            Some(f) => from_core(f.resolve(states, inputs))?,
            None => CoreFaults::default(),
        };
        let channel = from_core(FaultChannel::new(core, states, inputs, dt, seed_of(seed)?))?;
        Ok(Self {
            channel,
            states,
            inputs,
            x: vec![0.0; states],
        })
    }

    /// The measurement of the true state ``x`` at time ``t``: ``(measured, present)``, NaN while missing.
    ///
    /// Parameters
    /// ----------
    /// t : float
    ///     Time, s.
    /// x : array_like
    ///     The true state, shape ``(states,)``.
    ///
    /// Returns
    /// -------
    /// tuple of (numpy.ndarray, bool)
    fn measure<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, bool)> {
        let n = self.states;
        read_into(x, "x", |s| s == [n], || format!("({n},)"), &mut self.x)?;
        let mut out = vec![0.0; n];
        let present = self.channel.measure(t, &self.x, &mut out);
        Ok((PyArray1::from_vec(py, out), present))
    }

    /// The input the plant receives for the command ``u`` of this step: ``(applied, limited)``. Call once per
    /// step, in order.
    ///
    /// Parameters
    /// ----------
    /// u : array_like
    ///     The commanded input, shape ``(inputs,)``.
    ///
    /// Returns
    /// -------
    /// tuple of (numpy.ndarray, bool)
    fn actuate<'py>(&mut self, py: Python<'py>, u: &Bound<'py, PyAny>) -> PyResult<(Bound<'py, PyArray1<f64>>, bool)> {
        let n = self.inputs;
        let mut command = vec![0.0; n];
        read_into(u, "u", |s| s == [n], || format!("({n},)"), &mut command)?;
        let mut out = vec![0.0; n];
        let limited = self.channel.actuate(&command, &mut out);
        Ok((PyArray1::from_vec(py, out), limited))
    }

    /// The payload step ``(t, factor)``, or None.
    #[getter]
    fn payload(&self) -> Option<(f64, f64)> {
        self.channel.faults().payload
    }
}

/// The summary of one output's statistics and the run's counts, as the dict of ``SimulationResult.summary``.
pub(crate) fn summary_to_dict<'py, const U: usize>(
    py: Python<'py>,
    s: &Summary<f64, U>,
    wall: f64,
) -> PyResult<Bound<'py, PyDict>> {
    summary_from_outputs(py, std::slice::from_ref(s), U, wall)
}

/// The dict of per-output statistics `outputs` (each with `width` outputs, concatenated) and shared counts.
fn summary_from_outputs<'py, const U: usize>(
    py: Python<'py>,
    outputs: &[Summary<f64, U>],
    width: usize,
    wall: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let collect = |f: fn(&Summary<f64, U>) -> [f64; U]| -> Vec<f64> {
        outputs.iter().flat_map(|s| f(s).into_iter().take(width)).collect()
    };
    let first = outputs
        .first()
        .ok_or_else(|| error::design("a summary needs at least one output".into()))?;
    let dict = PyDict::new(py);
    dict.set_item("rms_error", collect(|s| s.rms_error))?;
    dict.set_item("max_error", collect(|s| s.max_error))?;
    dict.set_item("rms_error_last_5s", collect(|s| s.rms_error_tail))?;
    dict.set_item("max_error_last_5s", collect(|s| s.max_error_tail))?;
    dict.set_item("peak_u", collect(|s| s.peak_u))?;
    dict.set_item("time_saturated", first.time_saturated)?;
    dict.set_item("deadzone_fraction", first.deadzone_fraction)?;
    dict.set_item("supervisor_interventions", first.supervisor_interventions)?;
    dict.set_item("projections", first.projections)?;
    dict.set_item("steps", first.steps)?;
    dict.set_item("diverged", first.diverged_at.is_some())?;
    dict.set_item("diverged_at", first.diverged_at)?;
    dict.set_item("wall_time_s", wall)?;
    Ok(dict)
}

/// The statistics of a recorded run, as :meth:`SimulationResult.summary` gives them: the same implementation as
/// the native loop's.
///
/// Parameters
/// ----------
/// t : numpy.ndarray
///     Times of the steps taken, shape ``(K,)``.
/// e : numpy.ndarray
///     True tracking errors ``y - y_d``, shape ``(K, n)``.
/// u : numpy.ndarray
///     Commanded inputs, shape ``(K, n)``.
/// dt : float
///     The control period, s.
/// steps : int
///     The steps the run was to take (the tail is the last ``window`` seconds of ``steps * dt``).
/// window : float
///     Length of the tail, s.
/// in_deadzone, supervised, saturated : numpy.ndarray of bool, optional
///     Per step, shape ``(K,)``.
/// projected : numpy.ndarray of int, optional
///     Projected components per step, shape ``(K,)``.
/// diverged_at : float, optional
///     The time the run stopped early, if it did.
/// wall_time_s : float
///     Wall-clock time of the run.
///
/// Returns
/// -------
/// dict
#[pyfunction]
#[pyo3(signature = (t, e, u, *, dt, steps, window = 5.0, in_deadzone = None, supervised = None, saturated = None,
                    projected = None, diverged_at = None, wall_time_s = 0.0))]
#[allow(clippy::too_many_arguments)]
pub fn summarise<'py>(
    py: Python<'py>,
    t: PyReadonlyArray1<'py, f64>,
    e: PyReadonlyArray2<'py, f64>,
    u: PyReadonlyArray2<'py, f64>,
    dt: f64,
    steps: u64,
    window: f64,
    in_deadzone: Option<PyReadonlyArray1<'py, bool>>,
    supervised: Option<PyReadonlyArray1<'py, bool>>,
    saturated: Option<PyReadonlyArray1<'py, bool>>,
    projected: Option<PyReadonlyArray1<'py, i64>>,
    diverged_at: Option<f64>,
    wall_time_s: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let k = t.len();
    let n = e.shape().get(1).copied().unwrap_or(0);
    if n == 0 || e.shape() != [k, n] {
        return Err(error::dimension("e", e.shape(), &format!("({k}, n) with n >= 1")));
    }
    if u.shape() != [k, n] {
        return Err(error::dimension("u", u.shape(), &format!("({k}, {n})")));
    }
    let flag = |a: &Option<PyReadonlyArray1<'py, bool>>, name: &str| -> PyResult<Option<Vec<bool>>> {
        a.as_ref()
            .map(|a| {
                if a.len() == k {
                    Ok(a.as_array().to_vec())
                } else {
                    Err(error::dimension(name, a.shape(), &format!("({k},)")))
                }
            })
            .transpose()
    };
    let (deadzone, supervised, saturated) = (
        flag(&in_deadzone, "in_deadzone")?,
        flag(&supervised, "supervised")?,
        flag(&saturated, "saturated")?,
    );
    let projected = projected
        .as_ref()
        .map(|a| {
            if a.len() == k {
                Ok(a.as_array()
                    .iter()
                    .map(|&v| u64::try_from(v).unwrap_or(0))
                    .collect::<Vec<u64>>())
            } else {
                Err(error::dimension("projected", a.shape(), &format!("({k},)")))
            }
        })
        .transpose()?;
    let (t, e, u) = (t.as_array(), e.as_array(), u.as_array());
    let at = |v: &Option<Vec<bool>>, j: usize| v.as_ref().and_then(|v| v.get(j)).copied().unwrap_or(false);
    let outputs: Vec<Summary<f64, 1>> = (0..n)
        .map(|i| {
            let mut statistics = Statistics::<f64, 1>::new(dt, steps, window);
            for j in 0..k {
                let flags = StepFlags {
                    in_deadzone: at(&deadzone, j),
                    supervised: at(&supervised, j),
                    projected: projected.as_ref().and_then(|p| p.get(j)).copied().unwrap_or(0),
                    saturated: at(&saturated, j),
                };
                statistics.record(t[j], &SVector::from([e[(j, i)]]), &SVector::from([u[(j, i)]]), flags);
            }
            statistics.finish(diverged_at)
        })
        .collect();
    summary_from_outputs(py, &outputs, 1, wall_time_s)
}

/// Everything a native run records per step, preallocated.
#[derive(Default)]
struct Recording {
    t: Vec<f64>,
    x: Vec<f64>,
    measured: Vec<f64>,
    reference: Vec<f64>,
    u: Vec<f64>,
    applied: Vec<f64>,
    sigma: Vec<f64>,
    lyapunov: Vec<f64>,
    norms: Vec<f64>,
    last_norms: Vec<f64>,
    in_deadzone: Vec<bool>,
    supervised: Vec<bool>,
    saturated: Vec<bool>,
    projected: Vec<i64>,
}

impl Recording {
    fn with_capacity(steps: usize, states: usize, inputs: usize, order: usize) -> Self {
        Self {
            t: Vec::with_capacity(steps),
            x: Vec::with_capacity(steps * states),
            measured: Vec::with_capacity(steps * states),
            reference: Vec::with_capacity(steps * inputs * (order + 1)),
            u: Vec::with_capacity(steps * inputs),
            applied: Vec::with_capacity(steps * inputs),
            sigma: Vec::with_capacity(steps * inputs),
            lyapunov: Vec::with_capacity(steps),
            norms: Vec::with_capacity(steps * inputs * 3),
            last_norms: Vec::with_capacity(inputs * 3),
            in_deadzone: Vec::with_capacity(steps),
            supervised: Vec::with_capacity(steps),
            saturated: Vec::with_capacity(steps),
            projected: Vec::with_capacity(steps),
        }
    }

    fn into_dict<'py>(
        self,
        py: Python<'py>,
        dict: &Bound<'py, PyDict>,
        states: usize,
        inputs: usize,
        order: usize,
    ) -> PyResult<()> {
        let k = self.t.len();
        let put2 = |name: &str, values: Vec<f64>, width: usize| -> PyResult<()> {
            dict.set_item(name, PyArray1::from_vec(py, values).reshape([k, width])?)
        };
        let faulty = self.measured.len() == self.x.len();
        dict.set_item("t", PyArray1::from_vec(py, self.t))?;
        put2("x", self.x, states)?;
        if faulty {
            put2("x_measured", self.measured, states)?;
            put2("u_applied", self.applied, inputs)?;
        }
        dict.set_item(
            "reference",
            PyArray1::from_vec(py, self.reference).reshape([k, inputs, order + 1])?,
        )?;
        put2("u", self.u, inputs)?;
        put2("sigma", self.sigma, inputs)?;
        dict.set_item("lyapunov", PyArray1::from_vec(py, self.lyapunov))?;
        dict.set_item(
            "parameter_norms",
            PyArray1::from_vec(py, self.norms).reshape([k, inputs, 3])?,
        )?;
        dict.set_item("in_deadzone", PyArray1::from_vec(py, self.in_deadzone))?;
        dict.set_item("supervised", PyArray1::from_vec(py, self.supervised))?;
        dict.set_item("saturated", PyArray1::from_vec(py, self.saturated))?;
        dict.set_item("projected", PyArray1::from_vec(py, self.projected))?;
        Ok(())
    }
}

/// What a native run needs besides the plant and the controller.
struct Setup {
    faults: CoreFaults<f64>,
    seed: u64,
    horizon: Horizon<f64>,
    record: bool,
}

/// What a native run gives back.
struct Run<const U: usize> {
    summary: Summary<f64, U>,
    stop: Option<(u64, nfcore::Error)>,
    recording: Option<Recording>,
    x_final: Vec<f64>,
    wall: f64,
}

/// The native loop of a built-in plant, without the GIL: nfpaper's [`run_with`] over the fault channel.
fn native<Pl, R, const N: usize, const U: usize, const P: usize>(
    plant: Pl,
    reference: R,
    x0: SVector<f64, N>,
    core: &mut CoreController,
    setup: Setup,
) -> nfcore::Result<Run<U>>
where
    Pl: Plant<f64, N, U> + Perturb<f64> + Copy,
    R: Reference<f64, U>,
{
    let loaded = setup
        .faults
        .payload
        .map(|(t, factor)| plant.with_payload(factor).map(|p| (t, p)))
        .transpose()?;
    let Horizon { dt, steps, .. } = setup.horizon;
    let ideal = setup.faults.is_none();
    let mut channel = FaultChannel::new(setup.faults, N, U, dt, setup.seed)?;
    let mut recording = setup
        .record
        .then(|| Recording::with_capacity(usize::try_from(steps).unwrap_or(0), N, U, P));
    let start = Instant::now();
    let mut tracker = Runtime::new(core);
    let plants = Plants {
        plant: &plant,
        payload: loaded.as_ref().map(|(t, p)| (*t, p)),
    };
    let mut observe = |sample: &nfpaper::Sample<f64, N, U>, tracker: &Runtime<'_, f64>| {
        let Some(r) = recording.as_mut() else { return };
        r.t.push(sample.t);
        r.x.extend_from_slice(sample.x.as_slice());
        // Without faults the measurement is the state and the applied input the commanded one.
        if !ideal {
            r.measured.extend_from_slice(sample.measured.as_slice());
            r.applied.extend_from_slice(sample.applied.as_slice());
        }
        for i in 0..U {
            if let Some(column) = sample.target.0.as_slice().get(i * P..(i + 1) * P) {
                r.reference.extend_from_slice(column);
            }
            r.reference.push(sample.target.1[i]);
        }
        r.u.extend_from_slice(sample.u.as_slice());
        r.sigma.extend_from_slice(sample.step.sigma.as_slice());
        r.lyapunov.push(sample.step.lyapunov);
        // The norms change only when the parameters do: computed then, and carried over otherwise.
        if sample.step.adapted || r.norms.len() < 3 * U {
            let fresh = nfpaper::Tracker::<f64, P, U>::norms(tracker);
            r.last_norms.clear();
            r.last_norms.extend(fresh.iter().flatten());
        }
        r.norms.extend_from_slice(&r.last_norms);
        r.in_deadzone.push(sample.step.in_deadzone);
        r.supervised.push(sample.step.supervised);
        r.saturated.push(sample.saturated);
        r.projected
            .push(i64::try_from(sample.step.projected).unwrap_or(i64::MAX));
    };
    // Without faults the ideal channel gives the same run (tested) with less work per step.
    let outcome = if ideal {
        run_with::<_, _, _, _, _, N, U, P>(
            &mut tracker,
            plants,
            &reference,
            x0,
            setup.horizon,
            &mut Ideal,
            &mut observe,
        )
    } else {
        run_with::<_, _, _, _, _, N, U, P>(
            &mut tracker,
            plants,
            &reference,
            x0,
            setup.horizon,
            &mut channel,
            &mut observe,
        )
    };
    let wall = start.elapsed().as_secs_f64();
    Ok(Run {
        summary: outcome.summary,
        stop: outcome.stop,
        recording,
        x_final: outcome.state.iter().copied().collect(),
        wall,
    })
}

/// The number of control steps of `t_end` s at `dt`, checked.
fn horizon(t_end: f64, dt: f64, window: f64) -> PyResult<Horizon<f64>> {
    if !dt.is_finite() {
        return Err(error::non_finite("dt"));
    }
    if dt <= 0.0 {
        return Err(error::design(format!("`dt` = {dt} must be strictly positive")));
    }
    if !t_end.is_finite() {
        return Err(error::non_finite("t_end"));
    }
    if t_end <= 0.0 {
        return Err(error::design(format!("`t_end` = {t_end} must be strictly positive")));
    }
    if !(window.is_finite() && window >= 0.0) {
        return Err(error::design(format!("`window` = {window} must be finite and >= 0")));
    }
    let steps = (t_end / dt).round().max(1.0);
    if steps > MAX_STEPS as f64 {
        return Err(error::design(format!(
            "`t_end` / `dt` = {steps:e} steps exceeds the limit of {MAX_STEPS:e} steps of one run"
        )));
    }
    Ok(Horizon {
        dt,
        steps: steps as u64,
        window,
    })
}

/// Runs the native loop of `plant` and returns the result as a dict.
#[allow(clippy::too_many_arguments)]
fn dispatch<'py, Pl, R, const N: usize, const U: usize, const P: usize>(
    py: Python<'py>,
    plant: Pl,
    reference: R,
    x0: Option<&Bound<'py, PyAny>>,
    initial: SVector<f64, N>,
    controller: &Bound<'py, Controller>,
    faults: Option<PyRef<'py, Faults>>,
    seed: u64,
    horizon: Horizon<f64>,
    record: bool,
    in_place: bool,
) -> PyResult<Bound<'py, PyDict>>
where
    Pl: Plant<f64, N, U> + Perturb<f64> + Copy + Send,
    R: Reference<f64, U> + Send,
{
    let x0 = match x0 {
        Some(x) => {
            let mut v = SVector::<f64, N>::zeros();
            read_into(x, "x0", |s| s == [N], || format!("({N},)"), v.as_mut_slice())?;
            v
        }
        None => initial,
    };
    {
        let design = controller.borrow();
        let design = design.core().design();
        if (design.subsystems(), design.order()) != (U, P) {
            return Err(error::dimension(
                "controller (subsystems, order)",
                &[design.subsystems(), design.order()],
                &format!("({U}, {P}) for this plant"),
            ));
        }
    }
    let faults = match faults {
        Some(f) => from_core(f.resolve(N, U))?,
        None => CoreFaults::default(),
    };
    let setup = Setup {
        faults,
        seed,
        horizon,
        record,
    };
    let run = if in_place {
        let mut guard = controller.try_borrow_mut()?;
        let core = guard.core_mut();
        py.detach(move || native::<Pl, R, N, U, P>(plant, reference, x0, core, setup))
    } else {
        let mut core = controller.borrow().core().clone();
        py.detach(move || native::<Pl, R, N, U, P>(plant, reference, x0, &mut core, setup))
    };
    let run = from_core(run)?;
    let dict = PyDict::new(py);
    dict.set_item("summary", summary_to_dict(py, &run.summary, run.wall)?)?;
    let stop = match run.stop {
        Some((k, e)) => {
            let error: PyErr = CoreError(e).into();
            Some((k, k as f64 * horizon.dt, error.into_value(py)))
        }
        None => None,
    };
    dict.set_item("stop", stop)?;
    dict.set_item("x_final", PyArray1::from_vec(py, run.x_final))?;
    dict.set_item("steps", horizon.steps)?;
    if let Some(recording) = run.recording {
        recording.into_dict(py, &dict, N, U, P)?;
    }
    Ok(dict)
}

/// The closed loop of a built-in plant run natively, with the GIL released: one call per run.
///
/// Used by :func:`~neurofuzzy.simulate.simulate` for the built-in plants with their own reference and by
/// :func:`~neurofuzzy.simulate.run_case`; call those instead.
///
/// Parameters
/// ----------
/// plant : InvertedPendulum or TwoLinkRobot
///     The plant (perturbed with its ``perturbed`` method if wanted); it tracks its own reference.
/// controller : Controller
///     The controller; with ``in_place=True`` it adapts in place, otherwise a copy runs and it is unchanged.
/// t_end : float
///     Simulated time, s; ``round(t_end / dt)`` steps, at most ``1e8``.
/// dt : float
///     Control period and integration step, s.
/// x0 : array_like, optional
///     Initial state; default the plant's.
/// faults : Faults, optional
///     Faults in the loop.
/// seed : int
///     Seed of the measurement noise.
/// record : bool
///     Whether to return the trajectories.
/// in_place : bool
///     Whether ``controller`` itself runs.
/// window : float
///     Length of the tail of the statistics, s.
///
/// Returns
/// -------
/// dict
///     ``summary`` (the dict of :meth:`SimulationResult.summary`), ``stop`` (None, or ``(step, t, error)`` of
///     the step that stopped the run), ``x_final``, ``steps`` (planned) and, with ``record``, the arrays.
///
/// Raises
/// ------
/// TypeError
///     If ``plant`` is not a built-in plant.
/// DimensionError
///     If the controller's sizes or ``x0`` do not fit the plant.
/// DesignError
///     If ``dt``, ``t_end``, ``seed`` or a fault is out of range.
#[pyfunction]
#[pyo3(signature = (plant, controller, *, t_end, dt, x0 = None, faults = None, seed = None, record = true,
                    in_place = true, window = 5.0))]
#[allow(clippy::too_many_arguments)]
pub fn run_native<'py>(
    py: Python<'py>,
    plant: &Bound<'py, PyAny>,
    controller: &Bound<'py, Controller>,
    t_end: f64,
    dt: f64,
    x0: Option<&Bound<'py, PyAny>>,
    faults: Option<PyRef<'py, Faults>>,
    seed: Option<&Bound<'py, PyAny>>,
    record: bool,
    in_place: bool,
    window: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let horizon = horizon(t_end, dt, window)?;
    let seed = seed.map(seed_of).transpose()?.unwrap_or(0);
    if let Ok(p) = plant.extract::<PyRef<'py, InvertedPendulum>>() {
        let plant = p.plant();
        dispatch::<_, _, 2, 1, 2>(
            py,
            plant,
            nfplants::InvertedPendulum::<f64>::reference(),
            x0,
            nfplants::InvertedPendulum::initial_state(),
            controller,
            faults,
            seed,
            horizon,
            record,
            in_place,
        )
    } else if let Ok(p) = plant.extract::<PyRef<'py, TwoLinkRobot>>() {
        let plant = p.plant();
        dispatch::<_, _, 4, 2, 2>(
            py,
            plant,
            nfplants::TwoLinkRobot::<f64>::reference(),
            x0,
            nfplants::TwoLinkRobot::initial_state(),
            controller,
            faults,
            seed,
            horizon,
            record,
            in_place,
        )
    } else {
        Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "`plant` must be a built-in plant (InvertedPendulum or TwoLinkRobot) for the native loop, got {}",
            plant.get_type().name()?
        )))
    }
}

/// Adds this module's classes and functions to `_core`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Faults>()?;
    m.add_class::<FaultInjector>()?;
    m.add_function(wrap_pyfunction!(summarise, m)?)?;
    m.add_function(wrap_pyfunction!(run_native, m)?)?;
    Ok(())
}
