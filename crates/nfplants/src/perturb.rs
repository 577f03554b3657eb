//! Plant parameter perturbations: the built-in plants with their masses, lengths, inertias and friction scaled,
//! and the payload step of a robustness run (the robot's m2, the pendulum's pole mass).

use nfcore::{Error, Real, Result};

use crate::checks::factor;

/// Factors that scale groups of a plant's physical parameters; all 1 is the plant itself.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scaling<T> {
    /// Scales every mass.
    pub masses: T,
    /// Scales every length (and mass radius).
    pub lengths: T,
    /// Scales every rotor inertia.
    pub inertias: T,
    /// Scales every friction coefficient.
    pub friction: T,
}

impl<T: Real> Default for Scaling<T> {
    fn default() -> Self {
        Self {
            masses: T::one(),
            lengths: T::one(),
            inertias: T::one(),
            friction: T::one(),
        }
    }
}

impl<T: Real> Scaling<T> {
    /// Checks every factor against [`crate::checks::FACTOR_RANGE`].
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::OutOfRange`] naming the factor.
    pub fn validate(&self) -> Result<()> {
        factor("masses", self.masses)?;
        factor("lengths", self.lengths)?;
        factor("inertias", self.inertias)?;
        factor("friction", self.friction)
    }

    /// `Ok(())` if the factor `name` is exactly 1: the plant has no such parameter to scale.
    pub(crate) fn unit(name: &'static str, value: T) -> Result<()> {
        if value == T::one() {
            Ok(())
        } else {
            Err(Error::OutOfRange {
                name,
                value: value.to_f64(),
                min: 1.0,
                max: 1.0,
            })
        }
    }
}

/// A plant whose physical parameters can be perturbed for a robustness run.
pub trait Perturb<T: Real>: Sized {
    /// The same plant with its parameters scaled by `scaling`, validated.
    ///
    /// # Errors
    /// A factor outside [`crate::checks::FACTOR_RANGE`], a factor for a parameter the plant does not have (it
    /// must be 1), or a scaled parameter outside the plant's ranges; each names the factor or parameter.
    fn scaled(&self, scaling: &Scaling<T>) -> Result<Self>;

    /// The plant carrying `factor` times its payload mass (the robot's m2, the pendulum's pole mass).
    ///
    /// # Errors
    /// A factor outside [`crate::checks::FACTOR_RANGE`] or a mass outside the plant's range.
    fn with_payload(&self, factor: T) -> Result<Self>;
}
