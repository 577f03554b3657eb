//! # nfpy
//!
//! The native module `neurofuzzy._core`: a thin pyo3 layer over [`nfcore`]. It converts Python numbers and NumPy
//! arrays, validates their shapes, calls nfcore and maps [`nfcore::Error`] to the exceptions of
//! `neurofuzzy.errors`; the mathematics stays in nfcore.
//!
//! The modules mirror nfcore's:
//! - [`membership`] binds `Shape`, `LrSet` and `Membership`;
//! - [`rule_base`] binds `GridRuleBase`;
//! - [`error`] bridges [`nfcore::Error`] to Python exceptions.

use pyo3::prelude::*;

mod convert;
pub mod error;
pub mod membership;
pub mod rule_base;

/// Native core of neurofuzzy (Rust). Import from ``neurofuzzy`` instead.
#[pymodule]
#[pyo3(name = "_core")]
fn core_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<membership::Shape>()?;
    m.add_class::<membership::LrSet>()?;
    m.add_class::<membership::Membership>()?;
    m.add_class::<rule_base::GridRuleBase>()?;
    Ok(())
}
