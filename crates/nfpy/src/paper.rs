//! The experiments of section 7 as nfpaper sets them up: Python builds its controllers, rule bases and runs
//! from the same Rust code, so that a Python run and a Rust run of a seed are equal bit for bit.

use std::time::Instant;

use nalgebra::Dyn;
use nfpaper::{pendulum, robot};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::controller::Controller;
use crate::convert::to_array;
use crate::design::CoreDesign;
use crate::error::{self, from_core};
use crate::rule_base::GridRuleBase;
use crate::sized::DynController;
use crate::summary::summary_to_dict;

/// The experiment named `plant`, or a design error listing the two.
fn which(plant: &str) -> PyResult<bool> {
    match plant {
        "pendulum" => Ok(false),
        "robot" => Ok(true),
        _ => Err(error::design(format!(
            "`plant` = {plant:?} must be one of [\"pendulum\", \"robot\"]"
        ))),
    }
}

/// The settings of both experiments of section 7, as nfpaper defines them.
///
/// Returns
/// -------
/// dict
///     ``{"pendulum": {...}, "robot": {...}, "window": 5.0}``: ``alpha``, ``q``, ``rho``, ``deadzone`` (the
///     pendulum) or ``deadzones`` (the robot's two runs), ``dt``, ``duration``, ``c_u`` (the range of the
///     random initial centres) and, for the robot, ``fit_points`` and ``period`` of the least-squares fit.
#[pyfunction]
pub fn paper_settings(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let p = PyDict::new(py);
    p.set_item("alpha", pendulum::ALPHA.to_vec())?;
    p.set_item("q", pendulum::Q)?;
    p.set_item("rho", pendulum::RHO)?;
    p.set_item("deadzone", pendulum::DEADZONE)?;
    p.set_item("dt", pendulum::DT)?;
    p.set_item("duration", pendulum::DURATION)?;
    p.set_item("c_u", pendulum::C_U)?;
    let r = PyDict::new(py);
    r.set_item("alpha", robot::ALPHA.to_vec())?;
    r.set_item("q", robot::Q)?;
    r.set_item("rho", robot::RHO)?;
    r.set_item("deadzones", robot::DEADZONES.to_vec())?;
    r.set_item("dt", robot::DT)?;
    r.set_item("duration", robot::DURATION)?;
    r.set_item("c_u", robot::C_U)?;
    r.set_item("fit_points", robot::FIT_POINTS)?;
    r.set_item("period", robot::PERIOD)?;
    let all = PyDict::new(py);
    all.set_item("pendulum", p)?;
    all.set_item("robot", r)?;
    all.set_item("window", nfpaper::WINDOW)?;
    Ok(all)
}

/// The runtime-sized controller of an experiment.
fn core_controller(robot: bool, deadzone: Option<f64>, seed: u64) -> nfcore::Result<DynController> {
    if robot {
        robot::controller_in::<f64, Dyn, Dyn, Dyn, Dyn, Dyn>(deadzone.unwrap_or(robot::DEADZONES[0]), seed)
    } else {
        pendulum::controller_in::<f64, Dyn, Dyn, Dyn, Dyn, Dyn>(deadzone.unwrap_or(pendulum::DEADZONE), seed)
    }
}

/// The controller of an experiment of section 7, built by nfpaper.
///
/// Parameters
/// ----------
/// plant : {"pendulum", "robot"}
///     The experiment.
/// seed : int
///     Seed of the random initial centres.
/// deadzone : float, optional
///     The deadzone ``d_0``; default the experiment's (the robot's first run).
/// frozen : bool
///     Whether adaptation is switched off.
///
/// Returns
/// -------
/// Controller
#[pyfunction]
#[pyo3(signature = (plant, seed = 0, deadzone = None, frozen = false))]
pub fn paper_controller(
    py: Python<'_>,
    plant: &str,
    seed: u64,
    deadzone: Option<f64>,
    frozen: bool,
) -> PyResult<Controller> {
    // nfpaper builds it at runtime sizes; the binding runs it at the fixed sizes of its shape.
    let core = from_core(core_controller(which(plant)?, deadzone, seed))?;
    Controller::from_parts(py, core.design().clone(), core.parameters().clone(), frozen)
}

/// The rule base of an experiment of section 7: the pendulum's 25 rules or the robot's 256.
///
/// Parameters
/// ----------
/// plant : {"pendulum", "robot"}
///     The experiment.
///
/// Returns
/// -------
/// GridRuleBase
#[pyfunction]
pub fn paper_rule_base(plant: &str) -> PyResult<GridRuleBase> {
    let base = if which(plant)? {
        robot::rule_base_in::<f64, Dyn, Dyn, Dyn>()
    } else {
        pendulum::rule_base_in::<f64, Dyn, Dyn, Dyn>()
    };
    Ok(GridRuleBase(from_core(base)?))
}

/// The least-squares initial credits of the robot (section 6.2): ``omega`` with ``G-hat(x_k) ~ G0(x_k)`` at the
/// fit's points, ``G0`` the nominal robot's ``M^-1``.
///
/// Returns
/// -------
/// dict
///     ``omega`` (shape ``(2, 2, 256)``), ``rms_residual``, ``max_residual``, ``clipped``.
#[pyfunction]
pub fn paper_robot_credits(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let design: CoreDesign = from_core(robot::design_in(robot::DEADZONES[0]))?;
    let fit = from_core(robot::fitted_credits(&design))?;
    let (n, m) = (design.subsystems(), design.rules());
    let dict = PyDict::new(py);
    // Column i·n + j of the fit is ω_ij: in C order (i, j, rule) it is the column-major storage as is.
    dict.set_item("omega", to_array(py, &[n, n, m], fit.omega.as_slice().to_vec())?)?;
    dict.set_item("rms_residual", fit.rms_residual)?;
    dict.set_item("max_residual", fit.max_residual)?;
    dict.set_item("clipped", fit.clipped)?;
    Ok(dict)
}

/// The Rust run of an experiment of section 7: nfpaper's fixed-size controller on its plant for the full
/// duration, as ``cargo run --release -p nfpaper --example reproduce`` runs it. The GIL is released.
///
/// Parameters
/// ----------
/// plant : {"pendulum", "robot"}
///     The experiment.
/// seed : int
///     Seed of the random initial centres.
/// deadzone : float, optional
///     The deadzone ``d_0``; default the experiment's.
/// frozen : bool
///     Whether adaptation is switched off.
///
/// Returns
/// -------
/// dict
///     The summary, with the keys of :meth:`SimulationResult.summary`.
///
/// Raises
/// ------
/// NeuroFuzzyError
///     The error that stopped the run, if one did.
#[pyfunction]
#[pyo3(signature = (plant, seed = 0, deadzone = None, frozen = false))]
pub fn paper_experiment<'py>(
    py: Python<'py>,
    plant: &str,
    seed: u64,
    deadzone: Option<f64>,
    frozen: bool,
) -> PyResult<Bound<'py, PyDict>> {
    if which(plant)? {
        let d0 = deadzone.unwrap_or(robot::DEADZONES[0]);
        let (summary, wall) = py.detach(|| {
            let start = Instant::now();
            let summary = robot::controller::<f64>(d0, seed).and_then(|mut c| {
                c.freeze(frozen);
                robot::experiment(&mut c)
            });
            (summary, start.elapsed().as_secs_f64())
        });
        summary_to_dict(py, &from_core(summary)?, wall)
    } else {
        let d0 = deadzone.unwrap_or(pendulum::DEADZONE);
        let (summary, wall) = py.detach(|| {
            let start = Instant::now();
            let summary = pendulum::controller_in(d0, seed).and_then(|mut c: pendulum::PendulumController<f64>| {
                c.freeze(frozen);
                pendulum::experiment(&mut c)
            });
            (summary, start.elapsed().as_secs_f64())
        });
        summary_to_dict(py, &from_core(summary)?, wall)
    }
}

/// Adds this module's functions to `_core`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(paper_settings, m)?)?;
    m.add_function(wrap_pyfunction!(paper_controller, m)?)?;
    m.add_function(wrap_pyfunction!(paper_rule_base, m)?)?;
    m.add_function(wrap_pyfunction!(paper_robot_credits, m)?)?;
    m.add_function(wrap_pyfunction!(paper_experiment, m)?)?;
    Ok(())
}
