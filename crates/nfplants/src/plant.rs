//! The plant class of the paper: n subsystems of relative degree p, affine in the input (1), (3).
//!
//! ```text
//! y_i^(p) = f_i(x) + Σ_j g_ij(x) u_j + v_i(x, t),     i = 1..n                         (1), (3)
//!
//! x = (x_1, …, x_n),   x_i = (y_i, y_i', …, y_i^(p-1)),   N = n·p state entries, U = n inputs
//! ```
//!
//! `f`, `G` and `v` are unknown to the controller; they are exposed here for the baselines that assume them
//! known, for the least-squares initialisation's nominal `G0` (docs/design.md §4) and for tests.

use nalgebra::{SMatrix, SVector};
use nfcore::{Real, Result};

/// A plant of the class (1) with `N` state entries and `U` inputs (and as many outputs).
///
/// [`derivative`](Plant::derivative) is the full dynamics used for simulation; [`drift`](Plant::drift),
/// [`gain`](Plant::gain) and [`disturbance`](Plant::disturbance) are its affine decomposition, and for every `t`,
/// `x`, `u` the last entry of each subsystem's block of `derivative` equals `f + G u + v`.
pub trait Plant<T: Real, const N: usize, const U: usize> {
    /// The relative degree `p` of every subsystem, so that `N = U · p`.
    const RELATIVE_DEGREE: usize;

    /// Checks the plant's parameters: `Ok` means every evaluation with states and inputs inside
    /// [`crate::checks::STATE_MAX`] and [`crate::checks::INPUT_MAX`] is finite.
    ///
    /// # Errors
    /// A parameter outside its range, named.
    fn validate(&self) -> Result<()>;

    /// The state derivative `ẋ(t) = F(t, x, u)`, disturbance and friction included.
    fn derivative(&self, t: T, x: &SVector<T, N>, u: &SVector<T, U>) -> SVector<T, N>;

    /// The drift `f(x)` of (1): the input-free part of `y^(p)` that the model knows.
    fn drift(&self, x: &SVector<T, N>) -> SVector<T, U>;

    /// The input gain `G(x) = [g_ij(x)]` of (1).
    fn gain(&self, x: &SVector<T, N>) -> SMatrix<T, U, U>;

    /// The disturbance `v(x, t)` of (1): what acts on `y^(p)` besides `f` and `G u`.
    fn disturbance(&self, t: T, x: &SVector<T, N>) -> SVector<T, U>;

    /// The outputs `y_i`, the first entry of each subsystem's block `x_i`.
    fn output(&self, x: &SVector<T, N>) -> SVector<T, U> {
        SVector::from_fn(|i, _| {
            i.checked_mul(Self::RELATIVE_DEGREE)
                .and_then(|k| x.get(k))
                .copied()
                .unwrap_or_else(T::zero)
        })
    }

    /// `y^(p) = f(x) + G(x) u + v(x, t)`, (1) evaluated from the affine decomposition.
    fn highest_derivative(&self, t: T, x: &SVector<T, N>, u: &SVector<T, U>) -> SVector<T, U> {
        self.drift(x) + self.gain(x) * u + self.disturbance(t, x)
    }
}
