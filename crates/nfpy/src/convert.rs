//! Conversions between Python numbers, NumPy arrays and the `f64` slices nfcore works on.

use numpy::ndarray::{ArrayD, ArrayViewD, IxDyn};
use numpy::{
    AllowTypeChange, IntoPyArray, PyArrayDescrMethods, PyArrayDyn, PyArrayLikeDyn, PyArrayMethods, PyUntypedArray,
    PyUntypedArrayMethods, get_array_module,
};
use pyo3::buffer::PyBuffer;
use pyo3::exceptions::{PyOverflowError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyList, PyString, PyTuple};

use crate::error;

/// The Python type name of `x`, for error messages.
pub(crate) fn type_name(x: &Bound<'_, PyAny>) -> String {
    x.get_type()
        .name()
        .map_or_else(|_| "an object".into(), |n| n.to_string())
}

/// A `TypeError` naming the argument, what it must be and the type it had.
pub(crate) fn wrong_type(name: &str, needed: &str, x: &Bound<'_, PyAny>) -> PyErr {
    PyTypeError::new_err(format!("`{name}` must be {needed}, got {}", type_name(x)))
}

/// Whether `x` is a Python or NumPy boolean (which Python would otherwise take as the number 0 or 1).
fn is_bool(x: &Bound<'_, PyAny>) -> bool {
    x.is_instance_of::<PyBool>() || matches!(type_name(x).as_str(), "bool" | "bool_")
}

/// A real-number argument: a Python `float` or `int`, a NumPy scalar or 0-d array; booleans, strings and arrays
/// of one or more dimensions are refused with a `TypeError` naming the argument. NaN and infinity pass (the callers check them by name).
pub(crate) fn real(x: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    if let Ok(value) = x.cast::<PyFloat>() {
        return Ok(value.value());
    }
    const NEEDED: &str = "a real number (float or int)";
    let array_not_scalar = x
        .cast::<PyUntypedArray>()
        .is_ok_and(|a| a.ndim() != 0 || !b"iuf".contains(&a.dtype().kind()));
    if is_bool(x) || x.is_instance_of::<PyString>() || array_not_scalar {
        return Err(wrong_type(name, NEEDED, x));
    }
    x.extract::<f64>().map_err(|e| {
        if e.is_instance_of::<PyOverflowError>(x.py()) {
            error::design(format!("`{name}` is too large for a float"))
        } else {
            wrong_type(name, NEEDED, x)
        }
    })
}

/// The scalar form of an argument that takes a float or an array: as [`real`], its type error saying both.
fn scalar(x: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    real(x, name).map_err(|e| {
        if e.is_instance_of::<PyTypeError>(x.py()) {
            wrong_type(name, "a float or an array of floats", x)
        } else {
            e
        }
    })
}

/// An optional real-number argument: `None` gives `default`.
pub(crate) fn real_or(x: Option<&Bound<'_, PyAny>>, name: &str, default: f64) -> PyResult<f64> {
    x.map_or(Ok(default), |x| real(x, name))
}

/// An integer argument in `[min, max]`: a Python `int` or NumPy integer (booleans and floats refused).
pub(crate) fn integer(x: &Bound<'_, PyAny>, name: &str, min: usize, max: usize) -> PyResult<usize> {
    if is_bool(x) || x.is_instance_of::<PyFloat>() {
        return Err(wrong_type(name, "an int", x));
    }
    let out_of_range = || error::design(format!("`{name}` = {} must be an int in [{min}, {max}]", repr(x)));
    match x.extract::<i64>() {
        Ok(value) => usize::try_from(value)
            .ok()
            .filter(|v| (min..=max).contains(v))
            .ok_or_else(out_of_range),
        Err(e) if e.is_instance_of::<PyOverflowError>(x.py()) => Err(out_of_range()),
        Err(_) => Err(wrong_type(name, "an int", x)),
    }
}

/// A boolean argument: `True`/`False` or a NumPy boolean; anything else is a `TypeError` naming it.
pub(crate) fn flag(x: &Bound<'_, PyAny>, name: &str) -> PyResult<bool> {
    if is_bool(x) {
        return x.is_truthy();
    }
    Err(wrong_type(name, "True or False", x))
}

/// An optional boolean argument: `None` gives `default`.
pub(crate) fn flag_or(x: Option<&Bound<'_, PyAny>>, name: &str, default: bool) -> PyResult<bool> {
    x.map_or(Ok(default), |x| flag(x, name))
}

/// A string setting that must be one of `allowed`: a `TypeError` for a non-string, a design error listing the
/// allowed values otherwise.
pub(crate) fn choice<'a>(x: &Bound<'_, PyAny>, name: &str, allowed: &[&'a str]) -> PyResult<&'a str> {
    let value = x
        .cast::<PyString>()
        .map_err(|_| wrong_type(name, &format!("one of {allowed:?}"), x))?
        .to_cow()?;
    allowed
        .iter()
        .copied()
        .find(|&a| a == value)
        .ok_or_else(|| error::design(format!("`{name}` = {value:?} must be one of {allowed:?}")))
}

/// An instance of the native class `T` (cloned out), with a `TypeError` naming the argument otherwise.
pub(crate) fn instance<T>(x: &Bound<'_, PyAny>, name: &str) -> PyResult<T>
where
    T: pyo3::PyClass<Frozen = pyo3::pyclass::boolean_struct::True> + Clone + Sync,
{
    x.cast::<T>()
        .map(|bound| bound.get().clone())
        .map_err(|_| wrong_type(name, &format!("a {}", T::NAME), x))
}

/// The items of a list or tuple argument (strings and other iterables are refused: a string is not a sequence
/// of anything this binding reads).
pub(crate) fn items<'py>(x: &Bound<'py, PyAny>, name: &str, needed: &str) -> PyResult<Vec<Bound<'py, PyAny>>> {
    if let Ok(list) = x.cast::<PyList>() {
        return Ok(list.iter().collect());
    }
    if let Ok(tuple) = x.cast::<PyTuple>() {
        return Ok(tuple.iter().collect());
    }
    Err(wrong_type(name, needed, x))
}

/// `repr(x)`, or a placeholder if even that fails.
fn repr(x: &Bound<'_, PyAny>) -> String {
    x.repr().map_or_else(|_| "?".into(), |r| r.to_string())
}

/// An index argument in `[0, len)`: an `IndexError` naming it when out of range, a `TypeError` for a non-int.
pub(crate) fn index_in(x: &Bound<'_, PyAny>, name: &str, len: usize) -> PyResult<usize> {
    if is_bool(x) || x.is_instance_of::<PyFloat>() {
        return Err(wrong_type(name, "an int", x));
    }
    match x.extract::<i64>() {
        Ok(value) => usize::try_from(value)
            .ok()
            .filter(|&v| v < len)
            .ok_or_else(|| error::index(name, value, len)),
        Err(e) if e.is_instance_of::<PyOverflowError>(x.py()) => Err(error::index(name, i64::MAX, len)),
        Err(_) => Err(wrong_type(name, "an int", x)),
    }
}

/// Applies `f` to a float (returning a float) or element-wise to an array-like (returning an array of its shape).
///
/// A Python `float` or `int`, or a NumPy scalar, gives a `float`; an `ndarray` (any dimension, including 0-d) or a
/// sequence gives a new `float64` array. NaN and infinity are refused with a [`error::non_finite`] error naming the
/// argument, so that every result is a number.
pub(crate) fn map_real<'py>(x: &Bound<'py, PyAny>, name: &str, f: impl Fn(f64) -> f64) -> PyResult<Bound<'py, PyAny>> {
    let py = x.py();
    if !x.is_instance_of::<PyUntypedArray>() && !x.is_instance_of::<PyList>() && !x.is_instance_of::<PyTuple>() {
        let value = scalar(x, name)?;
        finite(name, &[value])?;
        return Ok(PyFloat::new(py, f(value)).into_any());
    }
    let array = as_array(x, name)?;
    let view = array.as_array();
    if !view.iter().all(|v| v.is_finite()) {
        return Err(error::non_finite(name));
    }
    Ok(view.mapv(f).into_pyarray(py).into_any())
}

/// `x` as a read-only `float64` array of any shape: NumPy arrays and sequences of integers or floats.
///
/// Strings, booleans and other non-numeric data are refused (NumPy alone would parse `"0.5"` as a number and take
/// `True` as 1).
pub(crate) fn as_array<'py>(x: &Bound<'py, PyAny>, name: &str) -> PyResult<PyArrayLikeDyn<'py, f64, AllowTypeChange>> {
    let py = x.py();
    let not_numeric = || wrong_type(name, "a float or an array of floats", x);
    let array = match x.cast::<PyUntypedArray>() {
        Ok(array) => array.clone(),
        Err(_) => get_array_module(py)?
            .getattr("asarray")?
            .call1((x,))
            .map_err(|_| not_numeric())?
            .cast_into::<PyUntypedArray>()
            .map_err(|_| not_numeric())?,
    };
    if !b"iuf".contains(&array.dtype().kind()) {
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

/// Copies an array-like of float64 values into `out` in C (row-major) order, after checking its shape.
///
/// `accept` decides whether a shape is allowed; a shape holding other than `out.len()` entries is refused anyway.
/// `needed` describes the allowed shapes for the error message (called only on error). An aligned C-contiguous
/// `float64` ndarray is copied straight from its memory (the fast path of the control step: no buffer-protocol
/// request, whose format string NumPy builds at every call); any other ndarray of float64 goes through the
/// buffer protocol's C-order copy, and anything else through [`as_array`].
pub(crate) fn read_into(
    x: &Bound<'_, PyAny>,
    name: &str,
    accept: impl Fn(&[usize]) -> bool,
    needed: impl Fn() -> String,
    out: &mut [f64],
) -> PyResult<()> {
    if let Ok(array) = x.cast::<PyArrayDyn<f64>>() {
        let shape = array.shape();
        if !accept(shape) || array.len() != out.len() {
            return Err(error::dimension(name, shape, &needed()));
        }
        if array.is_c_contiguous()
            && let Ok(values) = array.to_vec()
        {
            out.copy_from_slice(&values);
            return Ok(());
        }
        if let Ok(buffer) = PyBuffer::<f64>::get(x) {
            return buffer.copy_to_slice(x.py(), out);
        }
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
    if !x.is_instance_of::<PyUntypedArray>() && !x.is_instance_of::<PyList>() && !x.is_instance_of::<PyTuple>() {
        return Ok(vec![scalar(x, name)?; shape.iter().product()]);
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
