//! nfcore's [`Error`] as Python exceptions.
//!
//! The exception classes live in `neurofuzzy.errors` (plain Python, so they carry attributes and numpydoc
//! docstrings); this module imports them when an error is raised. Every class subclasses `ValueError`.

use nfcore::Error;
use pyo3::PyErr;
use pyo3::exceptions::PyIndexError;
use pyo3::prelude::*;

pyo3::import_exception!(neurofuzzy.errors, NeuroFuzzyError);
pyo3::import_exception!(neurofuzzy.errors, DesignError);
pyo3::import_exception!(neurofuzzy.errors, InfeasibleDesignError);
pyo3::import_exception!(neurofuzzy.errors, DimensionError);
pyo3::import_exception!(neurofuzzy.errors, NonFiniteError);
pyo3::import_exception!(neurofuzzy.errors, SingularError);
pyo3::import_exception!(neurofuzzy.errors, ConvergenceError);
pyo3::import_exception!(neurofuzzy.errors, NoRuleFiredError);

/// An nfcore [`Error`] on its way to Python (the orphan rule forbids `impl From<Error> for PyErr`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoreError(pub Error);

impl From<Error> for CoreError {
    fn from(error: Error) -> Self {
        Self(error)
    }
}

/// The Python class an [`Error`] is raised as.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Class {
    Design,
    InfeasibleDesign,
    Dimension,
    NonFinite,
    Singular,
    Convergence,
    NoRuleFired,
    /// A variant added to nfcore after this mapping was written.
    Base,
}

/// Which exception class `error` is raised as.
pub(crate) fn class_of(error: &Error) -> Class {
    match error {
        Error::NonPositive(_)
        | Error::OutOfRange { .. }
        | Error::NotHurwitz(_)
        | Error::NotHurwitzRoot { .. }
        | Error::Residual { .. }
        | Error::Inconsistent(_)
        | Error::Missing(_) => Class::Design,
        Error::Infeasible { .. } => Class::InfeasibleDesign,
        Error::Dimension { .. } => Class::Dimension,
        // A finite input that overflows in the arithmetic is reported with the non-finite inputs.
        Error::NonFinite(_) | Error::Overflow(_) => Class::NonFinite,
        Error::Singular(_) => Class::Singular,
        Error::NoConvergence(_) => Class::Convergence,
        Error::NoRuleFired => Class::NoRuleFired,
        _ => Class::Base,
    }
}

impl From<CoreError> for PyErr {
    fn from(CoreError(error): CoreError) -> Self {
        let message = error.to_string();
        match (class_of(&error), error) {
            (_, Error::Infeasible { rho, gamma_star }) => InfeasibleDesignError::new_err((message, gamma_star, rho)),
            (Class::Design, _) => DesignError::new_err(message),
            (Class::Dimension, _) => DimensionError::new_err(message),
            (Class::NonFinite, _) => NonFiniteError::new_err(message),
            (Class::Singular, _) => SingularError::new_err(message),
            (Class::Convergence, _) => ConvergenceError::new_err(message),
            (Class::NoRuleFired, _) => NoRuleFiredError::new_err(message),
            (Class::InfeasibleDesign | Class::Base, _) => NeuroFuzzyError::new_err(message),
        }
    }
}

/// `Ok` unchanged, an nfcore error as its Python exception.
pub(crate) fn from_core<T>(result: nfcore::Result<T>) -> Result<T, PyErr> {
    result.map_err(|error| CoreError(error).into())
}

/// As [`from_core`], with an error message that does not name an argument prefixed by `name`.
pub(crate) fn from_core_named<T>(result: nfcore::Result<T>, name: &str) -> Result<T, PyErr> {
    result.map_err(|error| {
        let err: PyErr = CoreError(error).into();
        Python::attach(|py| {
            let message = err.value(py).str().map(|s| s.to_string()).unwrap_or_default();
            if message.contains('`') {
                err
            } else {
                match class_of(&error) {
                    Class::Dimension => DimensionError::new_err(format!("`{name}`: {message}")),
                    Class::NonFinite => NonFiniteError::new_err(format!("`{name}`: {message}")),
                    _ if matches!(error, Error::Infeasible { .. }) => err,
                    Class::Design => DesignError::new_err(format!("`{name}`: {message}")),
                    _ => err,
                }
            }
        })
    })
}

/// A [`DimensionError`] for an array argument: its name, the shape it had and the shape it needs.
pub(crate) fn dimension(name: &str, found: &[usize], needed: &str) -> PyErr {
    DimensionError::new_err(format!("`{name}` has shape {}, needs shape {needed}", shape(found)))
}

/// A [`NonFiniteError`] naming the argument.
pub(crate) fn non_finite(name: &str) -> PyErr {
    NonFiniteError::new_err(format!("`{name}` must be finite (got NaN or infinity)"))
}

/// A [`NonFiniteError`] for an argument where infinity is allowed but NaN is not; `why` says where and what is.
pub(crate) fn not_a_number(name: &str, why: &str) -> PyErr {
    NonFiniteError::new_err(format!("`{name}` has {why}"))
}

/// A [`NonFiniteError`] for a result that overflowed because of the argument `name`.
pub(crate) fn non_finite_result(name: &str, why: &str) -> PyErr {
    NonFiniteError::new_err(format!("`{name}` is too large: {why}"))
}

/// A [`DesignError`] with the given message.
pub(crate) fn design(message: String) -> PyErr {
    DesignError::new_err(message)
}

/// An `IndexError` for an index outside `[0, len)`.
pub(crate) fn index(name: &str, value: i64, len: usize) -> PyErr {
    PyIndexError::new_err(format!("`{name}` = {value} is out of range: needs 0 <= {name} < {len}"))
}

/// A shape as Python prints it: `(3,)`, `(2, 4)`, `()`.
pub(crate) fn shape(dims: &[usize]) -> String {
    match dims {
        [single] => format!("({single},)"),
        _ => {
            let parts: Vec<String> = dims.iter().map(usize::to_string).collect();
            format!("({})", parts.join(", "))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_variant_has_its_own_class() {
        let cases = [
            (Error::NonFinite("x"), Class::NonFinite),
            (Error::NonPositive("x"), Class::Design),
            (
                Error::OutOfRange {
                    name: "x",
                    value: 2.0,
                    min: 0.0,
                    max: 1.0,
                },
                Class::Design,
            ),
            (
                Error::Dimension {
                    name: "x",
                    expected: 2,
                    found: 3,
                },
                Class::Dimension,
            ),
            (
                Error::Infeasible {
                    rho: 0.02,
                    gamma_star: 0.3162,
                },
                Class::InfeasibleDesign,
            ),
            (Error::NotHurwitz("A"), Class::Design),
            (Error::Singular("G"), Class::Singular),
            (Error::NoConvergence("Riccati"), Class::Convergence),
            (Error::NoRuleFired, Class::NoRuleFired),
            (Error::Inconsistent("why"), Class::Design),
            (Error::Missing("deadzone"), Class::Design),
        ];
        for (error, class) in cases {
            assert_eq!(class_of(&error), class, "{error:?}");
        }
    }

    #[test]
    fn shapes_print_as_python_tuples() {
        assert_eq!(shape(&[]), "()");
        assert_eq!(shape(&[3]), "(3,)");
        assert_eq!(shape(&[2, 4]), "(2, 4)");
    }
}
