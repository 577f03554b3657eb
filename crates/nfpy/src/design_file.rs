//! `Design.save`, `Design.load`, `Controller.save` and `Controller.load`: the design file of
//! `neurofuzzy.design_file`, as methods.
//!
//! The TOML schema, its reader and its writer live in Python (`python/neurofuzzy/design_file.py`); these
//! methods call it, so there is one implementation of the file format on the Python side.

use pyo3::prelude::*;

use crate::controller::Controller;
use crate::design::Design;

/// The Python module that reads and writes design files.
const MODULE: &str = "neurofuzzy.design_file";

#[pymethods]
impl Controller {
    /// Writes this controller whole (design, learned parameters, counters, frozen) as a TOML design file.
    ///
    /// Parameters
    /// ----------
    /// path : str or os.PathLike
    ///     The file to write (replaced if it exists).
    ///
    /// Notes
    /// -----
    /// Floats are written in shortest round-trip form: :meth:`load` restores the controller bit for bit. The
    /// format is described in :mod:`neurofuzzy.design_file`.
    #[pyo3(name = "save")]
    fn save_file(slf: &Bound<'_, Self>, path: &Bound<'_, PyAny>) -> PyResult<()> {
        slf.py().import(MODULE)?.call_method1("save_controller", (slf, path))?;
        Ok(())
    }

    /// The controller saved in ``path`` by :meth:`save`, bit for bit.
    ///
    /// Parameters
    /// ----------
    /// path : str or os.PathLike
    ///     A controller file.
    ///
    /// Returns
    /// -------
    /// Controller
    ///
    /// Raises
    /// ------
    /// DesignError
    ///     If a key is unknown or missing or a value has the wrong type or shape (the message names the key),
    ///     or a value is invalid for the design (as the constructor checks it).
    /// InfeasibleDesignError, DimensionError, NonFiniteError
    ///     As the constructor raises them.
    #[staticmethod]
    #[pyo3(name = "load")]
    fn load_file(py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<Py<Self>> {
        let controller = py.import(MODULE)?.call_method1("load_controller", (path,))?;
        Ok(controller.extract::<Py<Self>>()?)
    }
}

#[pymethods]
impl Design {
    /// Writes this design as a TOML design file.
    ///
    /// Parameters
    /// ----------
    /// path : str or os.PathLike
    ///     The file to write (replaced if it exists).
    ///
    /// Notes
    /// -----
    /// Floats are written in shortest round-trip form and ``P`` solved: :meth:`load` restores an equal design
    /// without solving anything. The format is described in :mod:`neurofuzzy.design_file`.
    #[pyo3(name = "save")]
    fn save_file(slf: &Bound<'_, Self>, path: &Bound<'_, PyAny>) -> PyResult<()> {
        slf.py().import(MODULE)?.call_method1("save_design", (slf, path))?;
        Ok(())
    }

    /// The design saved in ``path`` by :meth:`save`.
    ///
    /// Parameters
    /// ----------
    /// path : str or os.PathLike
    ///     A design file.
    ///
    /// Returns
    /// -------
    /// Design
    ///
    /// Raises
    /// ------
    /// DesignError
    ///     If a key is unknown or missing or a value has the wrong type or shape (the message names the key),
    ///     or a value is invalid for the design (as the constructor checks it).
    /// InfeasibleDesignError, DimensionError, NonFiniteError
    ///     As the constructor raises them.
    #[staticmethod]
    #[pyo3(name = "load")]
    fn load_file(py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<Py<Self>> {
        let design = py.import(MODULE)?.call_method1("load_design", (path,))?;
        Ok(design.extract::<Py<Self>>()?)
    }
}
