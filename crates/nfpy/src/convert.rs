//! Conversions between Python numbers, NumPy arrays and the `f64` slices nfcore works on.

use numpy::{
    AllowTypeChange, IntoPyArray, PyArrayDescrMethods, PyArrayLikeDyn, PyUntypedArray, PyUntypedArrayMethods,
    get_array_module,
};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyFloat;

use crate::error;

/// Applies `f` to a float (returning a float) or element-wise to an array-like (returning an array of its shape).
///
/// A Python `float` or `int`, or a NumPy scalar, gives a `float`; an `ndarray` (any dimension, including 0-d) or a
/// sequence gives a new `float64` array.
pub(crate) fn map_real<'py>(x: &Bound<'py, PyAny>, name: &str, f: impl Fn(f64) -> f64) -> PyResult<Bound<'py, PyAny>> {
    let py = x.py();
    if !x.is_instance_of::<PyUntypedArray>()
        && let Ok(value) = x.extract::<f64>()
    {
        return Ok(PyFloat::new(py, f(value)).into_any());
    }
    let array = as_array(x, name)?;
    let out = array.as_array().mapv(f);
    Ok(out.into_pyarray(py).into_any())
}

/// `x` as a read-only `float64` array of any shape: NumPy arrays and sequences of booleans, integers or floats.
///
/// Strings and other non-numeric data are refused (NumPy alone would parse `"0.5"` as a number).
pub(crate) fn as_array<'py>(x: &Bound<'py, PyAny>, name: &str) -> PyResult<PyArrayLikeDyn<'py, f64, AllowTypeChange>> {
    let py = x.py();
    let not_numeric = || {
        let kind = x
            .get_type()
            .name()
            .map_or_else(|_| "an object".into(), |n| n.to_string());
        PyTypeError::new_err(format!("`{name}` must be a float or an array of floats, got {kind}"))
    };
    let array = match x.cast::<PyUntypedArray>() {
        Ok(array) => array.clone(),
        Err(_) => get_array_module(py)?
            .getattr("asarray")?
            .call1((x,))
            .map_err(|_| not_numeric())?
            .cast_into::<PyUntypedArray>()
            .map_err(|_| not_numeric())?,
    };
    if !b"biuf".contains(&array.dtype().kind()) {
        return Err(not_numeric());
    }
    array.extract().map_err(|_: PyErr| not_numeric())
}

/// Checks that every entry is finite.
pub(crate) fn finite(name: &str, values: &[f64]) -> PyResult<()> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(error::non_finite(name))
    }
}

/// A non-negative integer argument, with a [`error::design`] error naming it otherwise.
pub(crate) fn index(name: &str, position: usize, value: i64) -> PyResult<usize> {
    usize::try_from(value).map_err(|_| {
        error::design(format!(
            "`{name}[{position}]` = {value} must be a non-negative state index"
        ))
    })
}
