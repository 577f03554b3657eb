//! The closed loop of Fig. 7 with the statistics of a reproduction: the controller steps at the control period,
//! the plant integrates by RK4 with the control held (zero-order hold).

use nalgebra::{Const, SMatrix, SVector};
use nfcore::{Real, Reference as Target, Result};
use nfplants::{Plant, Reference, rk4_step};

/// Running statistics of one closed-loop run, kept without storing the trajectory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary<T, const U: usize> {
    /// RMS of the position error `y_i − y_id` over the whole run.
    pub rms_error: [T; U],
    /// Largest `|y_i − y_id|`.
    pub max_error: [T; U],
    /// RMS of the position error over the last `window` seconds.
    pub rms_error_tail: [T; U],
    /// Largest `|u_i|`.
    pub peak_u: [T; U],
    /// Fraction of steps inside the deadzone.
    pub deadzone_fraction: T,
    /// Steps in which the supervisor changed Ĝ.
    pub supervisor_interventions: u64,
    /// Steps taken.
    pub steps: u64,
}

/// What the loop sees at each control step, for telemetry.
#[derive(Clone, Copy, Debug)]
pub struct Sample<T, const N: usize, const U: usize> {
    /// Time.
    pub t: T,
    /// Plant state before the step.
    pub x: SVector<T, N>,
    /// Desired outputs `y_d`.
    pub y_d: SVector<T, U>,
    /// The control applied over the next period.
    pub u: SVector<T, U>,
    /// Whether adaptation held still.
    pub in_deadzone: bool,
}

/// One control step as the loop sees it: the control and whether adaptation held still.
#[derive(Clone, Copy, Debug)]
pub struct Step<T, const U: usize> {
    /// The control to hold over the next period.
    pub u: SVector<T, U>,
    /// Whether `Σ σ_i² ≤ d_0²`.
    pub in_deadzone: bool,
    /// Whether the supervisor changed Ĝ.
    pub supervised: bool,
}

/// A controller the loop can drive: `P` is the relative degree, `U` the number of subsystems.
pub trait Tracker<T: Real, const P: usize, const U: usize> {
    /// One step at `state` (column `i` is `x_i`) towards `target`.
    ///
    /// # Errors
    /// The controller's step errors.
    fn track(&mut self, state: &SMatrix<T, P, U>, target: &Target<T, Const<P>, Const<U>>, dt: T) -> Result<Step<T, U>>;
}

/// Runs `controller` on `plant` from `x` for `steps` control periods of `dt`, tracking `reference`; the last
/// `window` seconds form the tail statistics. `observe` sees every step.
///
/// The plant's state has `N = U·P` entries ordered `(y_1, …, y_1^(P−1), y_2, …)`.
///
/// # Errors
/// The controller's step errors (a non-finite state means the plant diverged).
#[allow(clippy::too_many_arguments)]
pub fn run<T, C, Pl, R, const N: usize, const U: usize, const P: usize>(
    controller: &mut C,
    plant: &Pl,
    reference: &R,
    mut x: SVector<T, N>,
    dt: T,
    steps: u64,
    window: T,
    mut observe: impl FnMut(&Sample<T, N, U>),
) -> Result<Summary<T, U>>
where
    T: Real,
    C: Tracker<T, P, U>,
    Pl: Plant<T, N, U>,
    R: Reference<T, U>,
{
    let zero = [T::zero(); U];
    let mut sum = zero;
    let mut tail_sum = zero;
    let mut max_error = zero;
    let mut peak_u = zero;
    let mut tail_steps = 0u64;
    let mut deadzone = 0u64;
    let mut supervised = 0u64;
    let tail_start = T::lit(steps as f64) * dt - window;
    for k in 0..steps {
        let t = T::lit(k as f64) * dt;
        let state = SMatrix::<T, P, U>::from_fn(|r, c| x.get(c * P + r).copied().unwrap_or_else(T::zero));
        let target = Target {
            trajectory: SMatrix::<T, P, U>::from_fn(|r, c| {
                reference.derivative(r, t).get(c).copied().unwrap_or_else(T::zero)
            }),
            feedforward: reference.derivative(P, t),
        };
        let step = controller.track(&state, &target, dt)?;
        deadzone += u64::from(step.in_deadzone);
        supervised += u64::from(step.supervised);
        let y_d = reference.derivative(0, t);
        let in_tail = t >= tail_start;
        tail_steps += u64::from(in_tail);
        for i in 0..U {
            let e = state[(0, i)] - y_d[i];
            sum[i] += e * e;
            max_error[i] = max_error[i].max(e.abs());
            peak_u[i] = peak_u[i].max(step.u[i].abs());
            if in_tail {
                tail_sum[i] += e * e;
            }
        }
        observe(&Sample {
            t,
            x,
            y_d,
            u: step.u,
            in_deadzone: step.in_deadzone,
        });
        rk4_step(plant, t, &mut x, &step.u, dt);
    }
    let n = T::lit(steps.max(1) as f64);
    let tail_n = T::lit(tail_steps.max(1) as f64);
    Ok(Summary {
        rms_error: sum.map(|s| (s / n).sqrt()),
        max_error,
        rms_error_tail: tail_sum.map(|s| (s / tail_n).sqrt()),
        peak_u,
        deadzone_fraction: T::lit(deadzone as f64) / n,
        supervisor_interventions: supervised,
        steps,
    })
}
