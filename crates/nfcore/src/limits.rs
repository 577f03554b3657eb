//! The documented ceilings on sizes, checked (with checked arithmetic) before anything is allocated, so that no
//! size a caller passes can abort on allocation, overflow an index or run for hours.
//!
//! Each is far above what a controller of the paper's kind uses (order 2, 2 subsystems, 256 rules) and low enough
//! that the work it implies stays bounded: a step costs about `rules · subsystems²` operations, a Riccati design
//! about `order³` per Smith iteration, a numerical defuzzifier `points · rules` consequent evaluations.

use crate::error::{Error, Result};

/// The largest relative degree `p` (order of the error dynamics, size of each `P_i`).
pub const MAX_ORDER: usize = 64;

/// The largest number of subsystems `n`.
pub const MAX_SUBSYSTEMS: usize = 64;

/// The largest number of rules `m` of a grid rule base (e.g. 20 inputs with 2 labels, or 5 with 16).
pub const MAX_RULES: usize = 1 << 20;

/// The largest number of learned parameters `m · (2n + n²)` of a controller (128 MiB in `f64`).
pub const MAX_PARAMETERS: usize = 1 << 24;

/// The largest number of points of an [`crate::OutputGrid`].
pub const MAX_GRID_POINTS: usize = 1 << 24;

/// The largest `points · rules` of one numerical defuzzification, (9) or (11): about a second of work.
pub const MAX_GRID_EVALUATIONS: usize = 1 << 28;

/// The largest number of entries `points · rules` of the least-squares problem of [`crate::init`].
pub const MAX_FIT_ENTRIES: usize = 1 << 24;

/// `Ok(())` if `1 ≤ value ≤ max`, else [`Error::OutOfRange`] naming `name` with the allowed range.
pub(crate) fn at_most(name: &'static str, value: usize, max: usize) -> Result<()> {
    if (1..=max).contains(&value) {
        Ok(())
    } else {
        Err(Error::OutOfRange {
            name,
            value: value as f64,
            min: 1.0,
            max: max as f64,
        })
    }
}

/// The product of `factors`, or [`Error::OutOfRange`] naming `name` once it exceeds `max` (or overflows).
pub(crate) fn product(name: &'static str, factors: &[usize], max: usize) -> Result<usize> {
    let mut total: usize = 1;
    for &f in factors {
        total = total.checked_mul(f).filter(|&t| t <= max).ok_or(Error::OutOfRange {
            name,
            value: factors.iter().map(|&f| f as f64).product(),
            min: 1.0,
            max: max as f64,
        })?;
    }
    Ok(total)
}

/// Checks the sizes of a controller: `n`, `p`, `m` within their ceilings and `m · (2n + n²)` parameters at most
/// [`MAX_PARAMETERS`].
///
/// # Errors
/// [`Error::OutOfRange`] naming the size.
pub fn check_controller(subsystems: usize, order: usize, rules: usize) -> Result<()> {
    at_most("subsystems n", subsystems, MAX_SUBSYSTEMS)?;
    at_most("order p", order, MAX_ORDER)?;
    check_rules_and_count(subsystems, rules)
}

/// Checks the sizes of learned parameters: `n` and `m` within their ceilings and `m · (2n + n²)` parameters at
/// most [`MAX_PARAMETERS`].
///
/// # Errors
/// [`Error::OutOfRange`] naming the size.
pub fn check_parameters(subsystems: usize, rules: usize) -> Result<()> {
    at_most("subsystems n", subsystems, MAX_SUBSYSTEMS)?;
    check_rules_and_count(subsystems, rules)
}

/// The checks of `m` and of the parameter count, for `n` already within [`MAX_SUBSYSTEMS`].
fn check_rules_and_count(subsystems: usize, rules: usize) -> Result<()> {
    at_most("rules m", rules, MAX_RULES)?;
    // n ≤ 64, so 2n + n² cannot overflow.
    product(
        "parameters m (2n + n^2)",
        &[rules, 2 * subsystems + subsystems * subsystems],
        MAX_PARAMETERS,
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ceilings_are_enforced_with_checked_arithmetic() {
        assert!(check_controller(2, 2, 256).is_ok());
        assert!(matches!(
            check_controller(65, 2, 1),
            Err(Error::OutOfRange {
                name: "subsystems n",
                ..
            })
        ));
        assert!(matches!(
            check_controller(1, 0, 1),
            Err(Error::OutOfRange { name: "order p", .. })
        ));
        assert!(matches!(
            check_controller(64, 2, 1 << 20),
            Err(Error::OutOfRange {
                name: "parameters m (2n + n^2)",
                ..
            })
        ));
        assert!(matches!(
            product("x", &[usize::MAX, 2], usize::MAX),
            Err(Error::OutOfRange { name: "x", .. })
        ));
        assert_eq!(product("x", &[3, 5], 15), Ok(15));
        assert!(check_parameters(64, 4096).is_err() && check_parameters(2, 256).is_ok());
    }
}
