//! Parameter checks shared by the plants.

use nfcore::{Error, Real, Result};

/// `Ok(())` if `value` is finite.
pub(crate) fn finite<T: Real>(name: &'static str, value: T) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Error::NonFinite(name))
    }
}

/// `Ok(())` if `value` is finite and strictly positive.
pub(crate) fn positive<T: Real>(name: &'static str, value: T) -> Result<()> {
    finite(name, value)?;
    if value > T::zero() {
        Ok(())
    } else {
        Err(Error::NonPositive(name))
    }
}

/// `Ok(())` if `value` is finite and not negative.
pub(crate) fn non_negative<T: Real>(name: &'static str, value: T) -> Result<()> {
    finite(name, value)?;
    if value >= T::zero() {
        Ok(())
    } else {
        Err(Error::OutOfRange {
            name,
            value: value.to_f64(),
            min: 0.0,
            max: f64::INFINITY,
        })
    }
}
