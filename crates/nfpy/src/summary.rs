//! The statistics of a run as Python sees them: nfpaper's `Summary` as a dict, and `summarise` for a run
//! recorded by the loop driven from Python (the same `Statistics` as the native loop's).

use nalgebra::SVector;
use nfpaper::{Statistics, StepFlags, Summary};
use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::error;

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

/// Adds this module's function to `_core`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(summarise, m)?)?;
    Ok(())
}
