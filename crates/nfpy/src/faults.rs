//! The faults of a run from Python: the `Faults` class (nfpaper's faults with per-entry settings) and its
//! channel for a loop driven from Python (`FaultInjector`), the same code as the native loop's.

use nfpaper::faults::{FaultChannel, Faults as CoreFaults, MAX_DELAY};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyTuple};

use crate::convert::read_into;
use crate::error::{self, from_core};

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
/// saturation_aware : bool
///     Whether the controller is told the limits ``u_max``: its step limits ``u`` itself and adapts with the
///     limited input, pausing a saturated channel (the controller's default saturation policy; the loop driven
///     from Python passes ``input_limits`` to the controller's ``step``). Needs ``u_max``. Default False: only
///     the plant receives the limited input.
/// hold_missing : bool
///     Whether a missing measurement is given to the controller as missing: it holds its last control and does
///     not adapt (the loop driven from Python passes the measurement with ``on_missing="last"``). Default
///     False: the controller is given the last measurement present.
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
    saturation_aware: bool,
    hold_missing: bool,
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
            saturation_aware: self.saturation_aware,
            hold_missing: self.hold_missing,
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
        for (name, on) in [
            ("saturation_aware", self.saturation_aware),
            ("hold_missing", self.hold_missing),
        ] {
            if on {
                kwargs.set_item(name, true)?;
            }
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
                        dropouts = None, payload = None, saturation_aware = false, hold_missing = false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        noise_std: Option<&Bound<'_, PyAny>>,
        quantisation: Option<&Bound<'_, PyAny>>,
        u_max: Option<&Bound<'_, PyAny>>,
        rate_limit: Option<&Bound<'_, PyAny>>,
        delay: Option<&Bound<'_, PyAny>>,
        dropouts: Option<Vec<(f64, f64)>>,
        payload: Option<(f64, f64)>,
        saturation_aware: bool,
        hold_missing: bool,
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
            saturation_aware,
            hold_missing,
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

    /// Whether the controller is told the limits ``u_max`` (saturation-aware adaptation).
    #[getter]
    fn saturation_aware(&self) -> bool {
        self.saturation_aware
    }

    /// Whether a missing measurement makes the controller hold its last control without adapting.
    #[getter]
    fn hold_missing(&self) -> bool {
        self.hold_missing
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
        for (name, on) in [
            ("saturation_aware", self.saturation_aware),
            ("hold_missing", self.hold_missing),
        ] {
            if on {
                parts.push(format!("{name}=True"));
            }
        }
        format!("Faults({})", parts.join(", "))
    }
}

/// A seed argument: an integer in `[0, 2**64)`.
pub(crate) fn seed_of(seed: &Bound<'_, PyAny>) -> PyResult<u64> {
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

/// Adds this module's classes to `_core`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Faults>()?;
    m.add_class::<FaultInjector>()?;
    Ok(())
}
