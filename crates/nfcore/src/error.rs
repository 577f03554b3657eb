//! The one error type of the crate.
//!
//! Every variant names the offending parameter and, where one exists, the range that is allowed, so that a
//! message is enough to fix the call. Numbers are carried as `f64` whatever the scalar type, so the enum stays
//! `Copy` and independent of the generic parameter.

use core::fmt;

/// What went wrong, and with which parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// A value that must be finite is NaN or infinite.
    NonFinite(&'static str),
    /// A value that must be strictly positive is zero or negative.
    NonPositive(&'static str),
    /// A value lies outside its allowed closed interval `[min, max]`.
    OutOfRange {
        /// The parameter.
        name: &'static str,
        /// The value given.
        value: f64,
        /// Smallest allowed value.
        min: f64,
        /// Largest allowed value.
        max: f64,
    },
    /// A length or size does not match what the design was built for.
    Dimension {
        /// The parameter.
        name: &'static str,
        /// The size needed.
        expected: usize,
        /// The size given.
        found: usize,
    },
    /// The attenuation level ρ of the Riccati design (35) is below the smallest feasible one,
    /// `γ* = ‖Q^½ (sI − A)⁻¹ b‖∞`: no real stabilising solution exists.
    Infeasible {
        /// The ρ that was asked for.
        rho: f64,
        /// The smallest feasible ρ (the infimum; any ρ above it works).
        gamma_star: f64,
    },
    /// A matrix that must be Hurwitz (all eigenvalues in the open left half plane) is not.
    NotHurwitz(&'static str),
    /// A matrix is singular (or numerically so) where an inverse is required.
    Singular(&'static str),
    /// An iterative algorithm did not reach its tolerance.
    NoConvergence(&'static str),
    /// No rule fires for this input (every firing strength is zero), so no output is defined.
    NoRuleFired,
    /// A setting contradicts another one; the text says which and why.
    Inconsistent(&'static str),
    /// Every input is finite, but the named quantity computed from them overflows this scalar type (for
    /// example `u · σ` in an adaptation rate for a measurement of 1e200): the step is refused as a whole.
    Overflow(&'static str),
    /// The error dynamics `s^p + α_p s^(p−1) + … + α_1` of one subsystem are not Hurwitz: `root` (`re ± im j`)
    /// has a non-negative real part.
    NotHurwitzRoot {
        /// The parameter (`alpha`).
        name: &'static str,
        /// The subsystem (column of `alpha`).
        subsystem: usize,
        /// The real part of the root with the largest real part.
        re: f64,
        /// Its imaginary part (the root and its conjugate).
        im: f64,
    },
    /// A given matrix does not solve its equation: the relative residual is above the tolerance.
    Residual {
        /// The parameter and the equation, e.g. `riccati P of (35)`.
        name: &'static str,
        /// The subsystem the matrix belongs to.
        subsystem: usize,
        /// The relative residual found.
        residual: f64,
        /// The largest relative residual accepted.
        tolerance: f64,
    },
    /// A required argument of a builder was never set (it has no default).
    Missing(&'static str),
}

/// A value in a message: as written (`0.5`, `1000`) between 1e-4 and 1e16, in exponent form beyond
/// (`2.9833362924800834e-154`) rather than in hundreds of digits.
struct Number(f64);

impl fmt::Display for Number {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let magnitude = self.0.abs();
        if magnitude == 0.0 || (1e-4..1e16).contains(&magnitude) || !magnitude.is_finite() {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::NonFinite(name) => write!(f, "`{name}` must be finite (got NaN or infinity)"),
            Error::NonPositive(name) => write!(f, "`{name}` must be strictly positive"),
            Error::OutOfRange { name, value, min, max } => write!(
                f,
                "`{name}` = {} is outside the allowed range [{}, {}]",
                Number(value),
                Number(min),
                Number(max)
            ),
            Error::Dimension { name, expected, found } => write!(f, "`{name}` has size {found}, expected {expected}"),
            Error::Infeasible { rho, gamma_star } => write!(
                f,
                "rho = {rho} is infeasible: the Riccati equation (35) has a stabilising solution only for \
                 rho > gamma* = {gamma_star:.6} (the H-infinity norm of Q^1/2 (sI - A)^-1 b)"
            ),
            Error::NotHurwitz(name) => write!(f, "`{name}` must be Hurwitz (eigenvalues with negative real part)"),
            Error::Singular(name) => write!(f, "`{name}` is singular"),
            Error::NoConvergence(name) => write!(f, "{name} did not converge"),
            Error::NoRuleFired => write!(f, "no rule fires for this input (all firing strengths are zero)"),
            Error::Inconsistent(why) => write!(f, "inconsistent settings: {why}"),
            Error::Overflow(name) => write!(
                f,
                "`{name}` overflows: every input is finite, but too large for this scalar type; nothing changed"
            ),
            Error::NotHurwitzRoot {
                name,
                subsystem,
                re,
                im,
            } => write!(
                f,
                "`{name}` of subsystem {subsystem} is not Hurwitz: s^p + alpha_p s^(p-1) + ... + alpha_1 has the \
                 root {re} ± {}j with real part >= 0; every root needs a negative real part",
                im.abs()
            ),
            Error::Residual {
                name,
                subsystem,
                residual,
                tolerance,
            } => write!(
                f,
                "`{name}` of subsystem {subsystem} does not solve its equation: relative residual {residual:e} > \
                 {tolerance:e} (pass the solved matrix, or leave it out to have it solved)"
            ),
            Error::Missing(name) => write!(f, "`{name}` is required (it has no default)"),
        }
    }
}

impl core::error::Error for Error {}

/// Result with the crate's [`Error`].
pub type Result<T> = core::result::Result<T, Error>;

/// `Ok(value)` if it is finite, else [`Error::NonFinite`] naming it.
pub(crate) fn finite<T: crate::Real>(name: &'static str, value: T) -> Result<T> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::NonFinite(name))
    }
}

/// `Ok(value)` if it is finite and strictly positive.
pub(crate) fn positive<T: crate::Real>(name: &'static str, value: T) -> Result<T> {
    finite(name, value)?;
    if value > T::zero() {
        Ok(value)
    } else {
        Err(Error::NonPositive(name))
    }
}

/// `Ok(())` if every value is finite.
#[allow(dead_code)] // used by the controller
pub(crate) fn all_finite<'a, T: crate::Real>(
    name: &'static str,
    values: impl IntoIterator<Item = &'a T>,
) -> Result<()> {
    if values.into_iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Error::NonFinite(name))
    }
}

/// `Ok(())` if `found == expected`.
pub(crate) fn same_size(name: &'static str, expected: usize, found: usize) -> Result<()> {
    if expected == found {
        Ok(())
    } else {
        Err(Error::Dimension { name, expected, found })
    }
}
