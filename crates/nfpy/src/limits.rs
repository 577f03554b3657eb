//! Ceilings on the sizes Python may ask for, checked before anything is allocated or computed, so that a size
//! too large to allocate or to finish is a clear error rather than an aborted interpreter or a hang.
//!
//! The ceilings are far above what a controller needs (the paper's robot has order 2, 2 subsystems and 256
//! rules) and low enough that every allocation they allow fits in memory and every computation ends in seconds.

use crate::error;
use pyo3::PyResult;

/// The ceilings of the core that shape what Python may pass: order `p`, subsystems `n`, points of an output grid,
/// points × rules of a numerical defuzzification, and points × rules of the credit fit. The core's own checks
/// (`nfcore::limits::check_controller`, `check_parameters`) are called for the controller's sizes.
pub(crate) use nfcore::limits::{MAX_FIT_ENTRIES, MAX_GRID_EVALUATIONS, MAX_GRID_POINTS, MAX_ORDER, MAX_SUBSYSTEMS};

/// The largest batch output (states × rules) of a single call.
pub(crate) const MAX_BATCH_ENTRIES: usize = 1 << 26;

/// The largest credit fit counted as its SVD's work, `min(K, m)² · max(K, m)` for K points and m rules: `2^33`,
/// seconds.
pub(crate) const MAX_FIT_WORK: usize = 1 << 33;

/// Checks the size of a credit fit of `points` sample points over `rules` rules (the shape is `name`'s).
pub(crate) fn fit(name: &str, shape: &[usize], points: usize, rules: usize) -> PyResult<()> {
    let (small, large) = (points.min(rules), points.max(rules));
    let work = small.saturating_mul(small).saturating_mul(large);
    if points.saturating_mul(rules) > MAX_FIT_ENTRIES || work > MAX_FIT_WORK {
        return Err(error::dimension(
            name,
            shape,
            &format!(
                "(K, ...) with K * rules <= {MAX_FIT_ENTRIES} and min(K, rules)^2 * max(K, rules) <= {MAX_FIT_WORK} \
                 (rules = {rules}): use fewer points"
            ),
        ));
    }
    Ok(())
}

/// Checks an order `p` read from the shape of `name`.
pub(crate) fn order(name: &str, shape: &[usize], p: usize) -> PyResult<usize> {
    if (1..=MAX_ORDER).contains(&p) {
        Ok(p)
    } else {
        Err(error::dimension(
            name,
            shape,
            &format!("order p with 1 <= p <= {MAX_ORDER}"),
        ))
    }
}
