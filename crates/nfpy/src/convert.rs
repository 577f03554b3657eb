//! Conversions between Python numbers, NumPy arrays and the `f64` slices nfcore works on.

use numpy::ndarray::{ArrayD, ArrayViewD, IxDyn};
use numpy::{
    AllowTypeChange, IntoPyArray, PyArrayDescrMethods, PyArrayDyn, PyArrayLikeDyn, PyArrayMethods, PyUntypedArray,
    PyUntypedArrayMethods, get_array_module,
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

/// Copies an array-like of float64 values into `out` in C (row-major) order, after checking its shape.
///
/// `accept` decides whether a shape is allowed; a shape holding other than `out.len()` entries is refused anyway.
/// `needed` describes the allowed shapes for the error message (called only on error). A C-contiguous `float64` ndarray is read through a
/// read-only view without any conversion (the fast path of the control step); anything else goes through
/// [`as_array`].
pub(crate) fn read_into(
    x: &Bound<'_, PyAny>,
    name: &str,
    accept: impl Fn(&[usize]) -> bool,
    needed: impl Fn() -> String,
    out: &mut [f64],
) -> PyResult<()> {
    if let Ok(array) = x.cast::<PyArrayDyn<f64>>()
        && let Ok(view) = array.try_readonly()
    {
        return copy_checked(view.as_array(), name, &accept, &needed, out);
    }
    let array = as_array(x, name)?;
    copy_checked(array.as_array(), name, &accept, &needed, out)
}

/// The shape check and copy of [`read_into`]: a contiguous view is copied in one go.
fn copy_checked(
    view: ArrayViewD<'_, f64>,
    name: &str,
    accept: &impl Fn(&[usize]) -> bool,
    needed: &impl Fn() -> String,
    out: &mut [f64],
) -> PyResult<()> {
    let shape = view.shape();
    if !accept(shape) || view.len() != out.len() {
        return Err(error::dimension(name, shape, &needed()));
    }
    match view.as_slice() {
        Some(slice) => out.copy_from_slice(slice),
        None => out.iter_mut().zip(view.iter()).for_each(|(o, &v)| *o = v),
    }
    Ok(())
}

/// An array-like of exactly `shape`, as a new vector in C order.
pub(crate) fn read_shape(x: &Bound<'_, PyAny>, name: &str, shape: &[usize]) -> PyResult<Vec<f64>> {
    let mut out = vec![0.0; shape.iter().product()];
    read_into(x, name, |s| s == shape, || error::shape(shape), &mut out)?;
    Ok(out)
}

/// A float or an array-like of `shape`: a float fills every entry.
pub(crate) fn scalar_or_shape(x: &Bound<'_, PyAny>, name: &str, shape: &[usize]) -> PyResult<Vec<f64>> {
    if !x.is_instance_of::<PyUntypedArray>()
        && let Ok(value) = x.extract::<f64>()
    {
        return Ok(vec![value; shape.iter().product()]);
    }
    let array = as_array(x, name)?;
    if array.shape().is_empty() {
        let value = array.as_array().iter().copied().next().unwrap_or(f64::NAN);
        return Ok(vec![value; shape.iter().product()]);
    }
    read_shape(x, name, shape)
}

/// An array-like of any shape, with its shape and its values in C order.
pub(crate) fn read_any(x: &Bound<'_, PyAny>, name: &str) -> PyResult<(Vec<usize>, Vec<f64>)> {
    let array = as_array(x, name)?;
    let view = array.as_array();
    Ok((array.shape().to_vec(), view.iter().copied().collect()))
}

/// A new float64 array of `shape` from values in C order.
pub(crate) fn to_array<'py>(
    py: Python<'py>,
    shape: &[usize],
    values: Vec<f64>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let array = ArrayD::from_shape_vec(IxDyn(shape), values)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    Ok(PyArrayDyn::from_owned_array(py, array))
}
