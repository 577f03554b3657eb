//! Extensions of the control step beyond the paper (docs/paper-notes.md, "Saturation and missing measurements"):
//! an actuator that saturates, and a measurement that is missing.
//!
//! The paper's law assumes that the commanded `u` reaches the plant. With input limits `|u_i| ≤ u_max,i` the step
//! returns the limited `u`, the regressor w_i of (34) uses it (the input the plant actually receives), and a
//! [`Saturation`] policy says how the update treats a saturated channel. A missing measurement (NaN in `x`, or
//! [`crate::Controller::missing_step`]) holds the control by a [`Hold`] rule and skips adaptation.

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector};

use crate::error::{Error, Result};
use crate::real::Real;

/// How the update treats the subsystem whose input is at its limit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Saturation {
    /// The limited input enters the regressor; every subsystem keeps adapting.
    Regressor,
    /// As [`Self::Regressor`], and the update of a subsystem whose own input is at its limit pauses (its σ_i
    /// is taken as 0 in (34)), so the error the saturation causes is not learned as a model error (the default,
    /// chosen by measurement on the two-link robot).
    #[default]
    PauseChannel,
    /// As [`Self::Regressor`], and the whole update pauses while any input is at its limit.
    PauseAll,
}

/// What the step returns when the measurement is missing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Hold {
    /// The last control, unchanged (the default).
    #[default]
    Last,
    /// The safe value `u = 0`.
    Zero,
}

/// Options of one step; the default is the paper's step (no limits, a NaN measurement is an error).
#[derive(Clone, Copy, Debug)]
pub struct StepOptions<'a, T, N>
where
    T: Real,
    N: Dim,
    DefaultAllocator: Allocator<N>,
{
    /// The actuator's limits `u_max,i > 0` (`+∞` for none): the step returns `u` limited to `|u_i| ≤ u_max,i`.
    pub input_limits: Option<&'a OVector<T, N>>,
    /// How a saturated channel adapts (used only with `input_limits`).
    pub saturation: Saturation,
    /// `Some(hold)`: a measurement `x` with a NaN entry is missing, and the step holds the control by `hold`
    /// without adapting; `None`: it is an error, as in [`crate::Controller::step`].
    pub on_missing: Option<Hold>,
}

impl<T, N> Default for StepOptions<'_, T, N>
where
    T: Real,
    N: Dim,
    DefaultAllocator: Allocator<N>,
{
    fn default() -> Self {
        Self {
            input_limits: None,
            saturation: Saturation::default(),
            on_missing: None,
        }
    }
}

/// Checks the input limits: one per subsystem, each `> 0` (NaN is rejected, `+∞` means no limit).
///
/// # Errors
/// [`Error::Dimension`] or [`Error::OutOfRange`] naming `input_limits`.
pub(crate) fn check_limits<T: Real>(limits: &[T], subsystems: usize) -> Result<()> {
    crate::error::same_size("input_limits (subsystems n)", subsystems, limits.len())?;
    match limits.iter().find(|&&l| l <= T::zero() || l.partial_cmp(&l).is_none()) {
        Some(&l) => Err(Error::OutOfRange {
            name: "input_limits",
            value: l.to_f64(),
            min: 0.0,
            max: f64::INFINITY,
        }),
        None => Ok(()),
    }
}

/// Limits `u` to `|u_i| ≤ limits_i` in place; returns how many channels were at their limit, and marks them in
/// `saturated` (1 for a saturated channel, 0 otherwise).
pub(crate) fn limit<T, N>(u: &mut OVector<T, N>, limits: &OVector<T, N>, saturated: &mut OVector<T, N>) -> usize
where
    T: Real,
    N: Dim,
    DefaultAllocator: Allocator<N>,
{
    let mut count = 0;
    for ((u, &l), mark) in u.iter_mut().zip(limits.iter()).zip(saturated.iter_mut()) {
        let at_limit = u.abs() >= l;
        *u = if *u > l {
            l
        } else if *u < -l {
            -l
        } else {
            *u
        };
        *mark = if at_limit { T::one() } else { T::zero() };
        count += usize::from(at_limit);
    }
    count
}
