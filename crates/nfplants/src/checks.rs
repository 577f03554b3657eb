//! Parameter and signal checks shared by the plants, and the ranges they enforce.
//!
//! The ranges keep the plants' arithmetic away from overflow and subnormal denominators (a half-length of 5e-324,
//! a mass of 1e308); inside them the pendulum's RK4 step is finite (property-tested at the extremes), while the
//! robot's inertia determinant can still cancel at extreme combinations. The checked step therefore checks its
//! result as well: `Ok` is always finite and in range, anything else an error naming it.

use nfcore::{Error, Real, Result};

/// Smallest mass (kg), length (m) and inertia (kg·m²) a plant accepts.
pub const PHYSICAL_MIN: f64 = 1e-6;
/// Largest mass (kg), length (m) and inertia (kg·m²) a plant accepts.
pub const PHYSICAL_MAX: f64 = 1e6;
/// Largest gravitational acceleration (m/s²).
pub const GRAVITY_MAX: f64 = 1e3;
/// Largest magnitude of a friction or disturbance coefficient.
pub const COEFFICIENT_MAX: f64 = 1e6;
/// Largest magnitude of a state entry (rad, rad/s): beyond it a run has diverged.
pub const STATE_MAX: f64 = 1e6;
/// Largest magnitude of an input (N, N·m).
pub const INPUT_MAX: f64 = 1e9;
/// Smallest and largest scaling factor of a perturbation or a payload step.
pub const FACTOR_RANGE: (f64, f64) = (1e-3, 1e3);

/// `Ok(())` if `value` is finite.
pub(crate) fn finite<T: Real>(name: &'static str, value: T) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Error::NonFinite(name))
    }
}

/// `Ok(())` if `value` is finite and in `[min, max]`.
pub(crate) fn within<T: Real>(name: &'static str, value: T, min: f64, max: f64) -> Result<()> {
    finite(name, value)?;
    let v = value.to_f64();
    if (min..=max).contains(&v) {
        Ok(())
    } else {
        Err(Error::OutOfRange {
            name,
            value: v,
            min,
            max,
        })
    }
}

/// `Ok(())` if `value` is a mass, length or inertia in `[PHYSICAL_MIN, PHYSICAL_MAX]`.
pub(crate) fn physical<T: Real>(name: &'static str, value: T) -> Result<()> {
    finite(name, value)?;
    if value <= T::zero() {
        return Err(Error::NonPositive(name));
    }
    within(name, value, PHYSICAL_MIN, PHYSICAL_MAX)
}

/// `Ok(())` if `value` is a gravitational acceleration in `[0, GRAVITY_MAX]`.
pub(crate) fn gravity<T: Real>(name: &'static str, value: T) -> Result<()> {
    within(name, value, 0.0, GRAVITY_MAX)
}

/// `Ok(())` if `value` is a coefficient with `|value| ≤ COEFFICIENT_MAX`.
pub(crate) fn coefficient<T: Real>(name: &'static str, value: T) -> Result<()> {
    within(name, value, -COEFFICIENT_MAX, COEFFICIENT_MAX)
}

/// `Ok(())` if `value` is a scaling factor in [`FACTOR_RANGE`].
pub(crate) fn factor<T: Real>(name: &'static str, value: T) -> Result<()> {
    within(name, value, FACTOR_RANGE.0, FACTOR_RANGE.1)
}

/// `Ok(())` if every entry of `values` is finite with magnitude at most `max`.
pub(crate) fn bounded<'a, T: Real + 'a>(
    name: &'static str,
    values: impl IntoIterator<Item = &'a T>,
    max: f64,
) -> Result<()> {
    values.into_iter().try_for_each(|&v| within(name, v, -max, max))
}
