//! The classic fourth-order Runge-Kutta step, with the input held constant over the step (zero-order hold, as a
//! controller running at the step's period applies it).
//!
//! ```text
//! k1 = F(t, x, u)
//! k2 = F(t + h/2, x + h/2 k1, u)
//! k3 = F(t + h/2, x + h/2 k2, u)
//! k4 = F(t + h, x + h k3, u)
//! x(t + h) ≈ x + h/6 (k1 + 2 k2 + 2 k3 + k4)
//! ```
//!
//! The local error is `O(h⁵)`; over a fixed horizon the error is `O(h⁴)`.

use nalgebra::SVector;
use nfcore::Real;

use crate::plant::Plant;

/// Advances `x` from `t` to `t + dt` by one RK4 step of `plant` with the input `u` held.
///
/// ```
/// use nfplants::{InvertedPendulum, rk4_step};
/// use nalgebra::{Vector1, Vector2};
///
/// // With g = 0, no force and no disturbance, a pole passing upright at 1 rad/s turns by ω·dt in a short step.
/// let pendulum = InvertedPendulum::<f64> { g: 0.0, disturbance_amplitude: 0.0, ..Default::default() };
/// let mut x = Vector2::new(0.0, 1.0);
/// rk4_step(&pendulum, 0.0, &mut x, &Vector1::new(0.0), 1e-3);
/// assert!((x[0] - 1e-3).abs() < 1e-9);
/// ```
pub fn rk4_step<T, P, const N: usize, const U: usize>(plant: &P, t: T, x: &mut SVector<T, N>, u: &SVector<T, U>, dt: T)
where
    T: Real,
    P: Plant<T, N, U> + ?Sized,
{
    let half = dt * T::lit(0.5);
    let k1 = plant.derivative(t, x, u);
    let k2 = plant.derivative(t + half, &(*x + k1 * half), u);
    let k3 = plant.derivative(t + half, &(*x + k2 * half), u);
    let k4 = plant.derivative(t + dt, &(*x + k3 * dt), u);
    *x += (k1 + (k2 + k3) * T::lit(2.0) + k4) * (dt / T::lit(6.0));
}
