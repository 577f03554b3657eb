//! `Controller.rule_table` and the `to_fll`/`to_fis` exports of `FuzzySystem` and `Controller`, as methods.
//!
//! The tables and the file formats live in Python (`neurofuzzy.rules`, `neurofuzzy.export`); these methods call
//! them, so each has one implementation.

use pyo3::prelude::*;

use crate::controller::Controller;
use crate::fsrca::FuzzySystem;

#[pymethods]
impl Controller {
    /// Every rule of subsystem ``i``: its antecedent labels (named ``NB`` .. ``PB`` by their centres), the LMOM
    /// location (23), ``theta_c``, ``theta_a``, the credits ``omega_ij`` and the firing strength of the last
    /// step.
    ///
    /// Parameters
    /// ----------
    /// i : int
    ///     The subsystem, ``0 <= i < subsystems``.
    ///
    /// Returns
    /// -------
    /// neurofuzzy.rules.RuleTable
    ///     Records that convert with ``to_pandas()``, ``to_markdown()`` and ``to_csv()``.
    ///
    /// Raises
    /// ------
    /// IndexError
    ///     If ``i`` is not a subsystem index.
    fn rule_table<'py>(slf: &Bound<'py, Self>, i: usize) -> PyResult<Bound<'py, PyAny>> {
        slf.py()
            .import("neurofuzzy.rules")?
            .call_method1("rule_table", (slf, i))
    }

    /// The learned fuzzy systems of subsystem ``i`` (``f_hat`` and the learned part of each ``G_ij``) as
    /// zero-order Sugeno systems, see :func:`neurofuzzy.export.controller_sugeno`.
    ///
    /// Parameters
    /// ----------
    /// i : int
    ///     The subsystem.
    ///
    /// Returns
    /// -------
    /// dict of str to neurofuzzy.export.SugenoSystem
    ///     Each with ``to_fll()`` and ``to_fis()``.
    ///
    /// Raises
    /// ------
    /// neurofuzzy.export.ExportError
    ///     If a label has no built-in term in the formats, or the spreads are adapted (``theta_a != 0``).
    fn sugeno<'py>(slf: &Bound<'py, Self>, i: usize) -> PyResult<Bound<'py, PyAny>> {
        slf.py()
            .import("neurofuzzy.export")?
            .call_method1("controller_sugeno", (slf, i))
    }
}

#[pymethods]
impl FuzzySystem {
    /// The centre-average system (10) in fuzzylite's FLL, see :mod:`neurofuzzy.export`.
    ///
    /// Returns
    /// -------
    /// str
    ///     The FLL engine.
    ///
    /// Raises
    /// ------
    /// neurofuzzy.export.ExportError
    ///     If a label has no built-in fuzzylite term or a rule skews its consequent.
    fn to_fll(slf: &Bound<'_, Self>) -> PyResult<String> {
        let system = slf
            .py()
            .import("neurofuzzy.export")?
            .call_method1("fuzzy_system_sugeno", (slf,))?;
        system.call_method0("to_fll")?.extract()
    }

    /// The centre-average system (10) in MATLAB's FIS format, see :mod:`neurofuzzy.export`.
    ///
    /// Returns
    /// -------
    /// str
    ///     The FIS file's text.
    ///
    /// Raises
    /// ------
    /// neurofuzzy.export.ExportError
    ///     If a label has no built-in MATLAB term or a rule skews its consequent.
    fn to_fis(slf: &Bound<'_, Self>) -> PyResult<String> {
        let system = slf
            .py()
            .import("neurofuzzy.export")?
            .call_method1("fuzzy_system_sugeno", (slf,))?;
        system.call_method0("to_fis")?.extract()
    }
}
