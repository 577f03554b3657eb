//! # nfpy
//!
//! The native module `neurofuzzy._core`: a thin pyo3 layer over [`nfcore`]. It converts Python numbers and NumPy
//! arrays, validates their shapes, calls nfcore and maps [`nfcore::Error`] to the exceptions of
//! `neurofuzzy.errors`; the mathematics stays in nfcore.
//!
//! The modules mirror nfcore's:
//! - [`membership`] binds `Shape`, `LrSet` and `Membership`;
//! - [`rule_base`] binds `GridRuleBase`;
//! - [`fsrca`] binds the standalone `FuzzySystem`;
//! - [`riccati`] binds `companion`, `input_vector`, `gamma_star` and `solve_riccati`;
//! - [`design`] binds the immutable `Design` and [`parameters`] the learned `Parameters`;
//! - [`controller`] binds the `Controller` with its `StepResult`;
//! - [`init`] binds `fit_credits`;
//! - `design_file` adds `save` and `load` to `Design` and `Controller` (the design file, read and written in
//!   Python);
//! - [`plants`] binds nfplants' `InvertedPendulum` and `TwoLinkRobot`;
//! - [`paper`] binds nfpaper's setups of section 7;
//! - [`faults`], [`summary`] and [`simulation`] bind nfpaper's faults, statistics and native closed loop;
//! - [`error`] bridges [`nfcore::Error`] to Python exceptions; `convert` reads arguments by name;
//!   `limits` holds the ceilings on sizes checked before allocating.
// The doc comments of the bound classes and functions are their Python docstrings, in numpydoc: their literal
// blocks are Python and their brackets are Python lists, not Rust code blocks and intra-doc links.
#![allow(rustdoc::broken_intra_doc_links, rustdoc::invalid_rust_codeblocks)]

use pyo3::prelude::*;

pub mod controller;
mod convert;
pub mod design;
mod design_file;
pub mod error;
pub mod faults;
pub mod fsrca;
pub mod init;
mod limits;
pub mod membership;
pub mod paper;
pub mod parameters;
pub mod plants;
pub mod riccati;
pub mod rule_base;
mod rules;
pub mod simulation;
mod sized;
pub mod summary;

/// Native core of neurofuzzy (Rust). Import from ``neurofuzzy`` instead.
#[pymodule]
#[pyo3(name = "_core")]
fn core_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("_DEFAULTS", defaults(m.py())?)?;
    // The shapes `(n, p, K, L, M)` a controller runs at fixed sizes, for the tests.
    m.add("_FIXED_SHAPES", sized::FIXED_SHAPES.to_vec())?;
    m.add_class::<membership::Shape>()?;
    m.add_class::<membership::LrSet>()?;
    m.add_class::<membership::Membership>()?;
    m.add_class::<rule_base::GridRuleBase>()?;
    m.add_class::<fsrca::FuzzySystem>()?;
    m.add_function(wrap_pyfunction!(riccati::companion, m)?)?;
    m.add_function(wrap_pyfunction!(riccati::input_vector, m)?)?;
    m.add_function(wrap_pyfunction!(riccati::gamma_star, m)?)?;
    m.add_function(wrap_pyfunction!(riccati::solve_riccati, m)?)?;
    m.add_class::<design::Design>()?;
    m.add_class::<parameters::Parameters>()?;
    m.add_class::<controller::Controller>()?;
    m.add_class::<controller::StepResult>()?;
    m.add_function(wrap_pyfunction!(init::fit_credits, m)?)?;
    m.add_class::<plants::InvertedPendulum>()?;
    m.add_class::<plants::TwoLinkRobot>()?;
    faults::register(m)?;
    summary::register(m)?;
    simulation::register(m)?;
    paper::register(m)?;
    Ok(())
}

/// The design defaults of `nfcore::defaults`, by name, for `neurofuzzy.defaults`.
fn defaults(py: Python<'_>) -> PyResult<Bound<'_, pyo3::types::PyDict>> {
    use nfcore::defaults as d;
    let dict = pyo3::types::PyDict::new(py);
    dict.set_item("Q_SCALE", d::Q_SCALE)?;
    dict.set_item("RHO", d::RHO)?;
    dict.set_item("BOUNDARY_LAYER", d::BOUNDARY_LAYER)?;
    dict.set_item("DELTA", d::DELTA)?;
    dict.set_item("SHAPE_EXPONENT", d::SHAPE_EXPONENT)?;
    dict.set_item("INITIAL_CREDIT", d::INITIAL_CREDIT)?;
    dict.set_item("ADAPT_SPREADS", d::ADAPT_SPREADS)?;
    Ok(dict)
}
