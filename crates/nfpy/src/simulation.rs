//! The native closed loop of the built-in plants from Python, with the GIL released (`run_native`): nfpaper's
//! loop over the faults' channel, the trajectories written into preallocated buffers.

use std::time::Instant;

use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use nfcore::{Hold, Saturation};
use nfpaper::faults::{FaultChannel, Faults as CoreFaults};
use nfpaper::{Horizon, Ideal, Plants, Step, Summary, Told, Tracker, run_with};
use nfplants::{Perturb, Plant, Reference};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::controller::Controller;
use crate::convert::read_into;
use crate::error::{self, CoreError, from_core};
use crate::faults::{Faults, seed_of};
use crate::plants::{InvertedPendulum, TwoLinkRobot};
use crate::sized::{Core, DynReference};
use crate::summary::summary_to_dict;

/// Most control steps of one run: 1e8 (a day of the robot at 1 ms takes about 3 minutes natively).
pub const MAX_STEPS: u64 = 100_000_000;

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
    core: &mut dyn Core,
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
    let mut tracker = Looped::new(core, P, U);
    let plants = Plants {
        plant: &plant,
        payload: loaded.as_ref().map(|(t, p)| (*t, p)),
    };
    let mut observe = |sample: &nfpaper::Sample<f64, N, U>, tracker: &Looped<'_>| {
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

/// The loop's tracker over the binding's controller of any sizes: nfpaper's runtime tracker
/// (`nfpaper::runtime::Runtime`) step for step, on the controller at fixed sizes where the binding keeps it so.
struct Looped<'a> {
    core: &'a mut dyn Core,
    state: DMatrix<f64>,
    target: DynReference,
    limits: DVector<f64>,
}

impl<'a> Looped<'a> {
    fn new(core: &'a mut dyn Core, order: usize, subsystems: usize) -> Self {
        Self {
            core,
            state: DMatrix::zeros(order, subsystems),
            target: DynReference {
                trajectory: DMatrix::zeros(order, subsystems),
                feedforward: DVector::zeros(subsystems),
            },
            limits: DVector::zeros(subsystems),
        }
    }
}

impl<const P: usize, const U: usize> Tracker<f64, P, U> for Looped<'_> {
    fn track(
        &mut self,
        state: &SMatrix<f64, P, U>,
        target: &nfcore::Reference<f64, nalgebra::Const<P>, nalgebra::Const<U>>,
        dt: f64,
    ) -> nfcore::Result<Step<f64, U>> {
        let told = Told {
            input_limits: None,
            missing: false,
        };
        self.track_with(state, target, dt, &told)
    }

    /// The limits go to nfcore's saturation-aware step, a missing measurement to its hold (the last control).
    fn track_with(
        &mut self,
        state: &SMatrix<f64, P, U>,
        target: &nfcore::Reference<f64, nalgebra::Const<P>, nalgebra::Const<U>>,
        dt: f64,
        told: &Told<f64, U>,
    ) -> nfcore::Result<Step<f64, U>> {
        // The caller (`dispatch`) checked the controller's sizes against the plant's.
        copy(state.as_slice(), self.state.as_mut_slice());
        copy(target.trajectory.as_slice(), self.target.trajectory.as_mut_slice());
        copy(target.feedforward.as_slice(), self.target.feedforward.as_mut_slice());
        if told.missing {
            self.state.fill(f64::NAN);
        }
        if let Some(limits) = told.input_limits.as_ref() {
            copy(limits.as_slice(), self.limits.as_mut_slice());
        }
        let summary = self.core.step(
            &self.state,
            &self.target,
            dt,
            told.input_limits.as_ref().map(|_| &self.limits),
            Saturation::default(),
            told.missing.then_some(Hold::Last),
        )?;
        let entry = |v: &[f64], i: usize| v.get(i).copied().unwrap_or(0.0);
        Ok(Step {
            u: SVector::from_fn(|i, _| entry(self.core.control(), i)),
            sigma: SVector::from_fn(|i, _| entry(self.core.sigma(), i)),
            in_deadzone: summary.in_deadzone,
            supervised: summary.supervised,
            adapted: summary.adapted,
            projected: summary.projected,
            lyapunov: summary.lyapunov,
        })
    }

    fn norms(&self) -> [[f64; 3]; U] {
        core::array::from_fn(|i| {
            let (c, a, w) = self.core.norms(i).unwrap_or((f64::NAN, f64::NAN, f64::NAN));
            [c, a, w]
        })
    }
}

/// Copies `from` into `to` entry by entry.
fn copy(from: &[f64], to: &mut [f64]) {
    to.iter_mut().zip(from).for_each(|(t, &f)| *t = f);
}

/// The sizes `(subsystems, order)` of `controller`'s design.
fn design_sizes(controller: &Bound<'_, Controller>) -> (usize, usize) {
    controller.get().sizes()
}

/// Runs `f` without the GIL on `controller`'s core (`in_place`) or on a copy of it: the one place the native
/// loop reaches into the controller.
fn detached<T: Send>(
    py: Python<'_>,
    controller: &Bound<'_, Controller>,
    in_place: bool,
    f: impl FnOnce(&mut dyn Core) -> T + Send,
) -> PyResult<T> {
    let controller = controller.get();
    if in_place {
        Ok(controller.with_core_detached(py, f))
    } else {
        let mut core = controller.core_clone(py);
        Ok(py.detach(move || f(&mut *core)))
    }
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
    let sizes = design_sizes(controller);
    if sizes != (U, P) {
        return Err(error::dimension(
            "controller (subsystems, order)",
            &[sizes.0, sizes.1],
            &format!("({U}, {P}) for this plant"),
        ));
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
    let run = detached(py, controller, in_place, move |core| {
        native::<Pl, R, N, U, P>(plant, reference, x0, core, setup)
    })?;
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

/// Adds this module's function to `_core`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run_native, m)?)?;
    Ok(())
}
