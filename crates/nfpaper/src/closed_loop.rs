//! The closed loop of Fig. 7 with the statistics of a reproduction: the controller steps at the control period,
//! the plant integrates by the checked RK4 with the control held (zero-order hold).
//!
//! ```text
//! for k = 0 .. K−1,  t_k = k dt:
//!     x̃_k = measure(t_k, x_k)                  the channel: exact, or noisy, quantised, missing (held)
//!     u_k = controller(x̃_k, y_d(t_k), …)        adapts by (34) unless in the deadzone (36)
//!     u_k^applied = actuate(u_k)                 the channel: exact, or delayed, saturated, rate limited
//!     x_{k+1} = RK4(plant(t_k), t_k, x_k, u_k^applied, dt)     the plant after a payload step from t_payload on
//! ```
//!
//! A step whose controller fails or whose plant step leaves the plant's ranges stops the run: [`run_with`]
//! returns the statistics up to it with the step and the error.

use nalgebra::{Const, SMatrix, SVector};
use nfcore::{Error, Real, Reference as Target, Result};
use nfplants::{Plant, Reference, rk4_step_of_valid};

pub use crate::summary::{Statistics, StepFlags, Summary};

/// What the loop sees at each control step, for telemetry.
#[derive(Clone, Copy, Debug)]
pub struct Sample<T, const N: usize, const U: usize> {
    /// Step index.
    pub k: u64,
    /// Time.
    pub t: T,
    /// True plant state before the step.
    pub x: SVector<T, N>,
    /// The measurement the sensor gave (NaN while missing).
    pub measured: SVector<T, N>,
    /// Desired outputs `y_d`.
    pub y_d: SVector<T, U>,
    /// The target: the trajectory stacked like the state (entry `i·P + k` is `y_id^(k)`, `k < P`) and the
    /// feedforward `y_d^(P)`.
    pub target: (SMatrix<T, N, 1>, SVector<T, U>),
    /// The commanded control.
    pub u: SVector<T, U>,
    /// The control the plant received over the next period.
    pub applied: SVector<T, U>,
    /// Whether the actuator limited the control (saturation or rate limit).
    pub saturated: bool,
    /// The controller's step.
    pub step: Step<T, U>,
}

/// One control step as the loop sees it.
#[derive(Clone, Copy, Debug)]
pub struct Step<T, const U: usize> {
    /// The control to hold over the next period.
    pub u: SVector<T, U>,
    /// `σ_i = bᵀ P_i e_i`.
    pub sigma: SVector<T, U>,
    /// Whether `Σ σ_i² ≤ d_0²`.
    pub in_deadzone: bool,
    /// Whether the supervisor changed Ĝ.
    pub supervised: bool,
    /// Whether the parameters changed.
    pub adapted: bool,
    /// Parameter components the projection acted on.
    pub projected: usize,
    /// `V = ½ Σ e_iᵀ P_i e_i`.
    pub lyapunov: T,
}

/// A controller the loop can drive: `P` is the relative degree, `U` the number of subsystems.
pub trait Tracker<T: Real, const P: usize, const U: usize> {
    /// One step at `state` (column `i` is `x_i`) towards `target`.
    ///
    /// # Errors
    /// The controller's step errors.
    fn track(&mut self, state: &SMatrix<T, P, U>, target: &Target<T, Const<P>, Const<U>>, dt: T) -> Result<Step<T, U>>;

    /// The norms `(‖θc_i‖, ‖θa_i‖, ‖ω_i·‖)` of each subsystem's parameters.
    fn norms(&self) -> [[T; 3]; U];

    /// [`track`](Tracker::track) told what the channel knows: the actuator's limits and whether the measurement
    /// is missing (then `state` holds the last one present). A tracker that cannot use them tracks as
    /// [`track`](Tracker::track) does.
    ///
    /// # Errors
    /// The controller's step errors.
    fn track_with(
        &mut self,
        state: &SMatrix<T, P, U>,
        target: &Target<T, Const<P>, Const<U>>,
        dt: T,
        _told: &Told<T, U>,
    ) -> Result<Step<T, U>> {
        self.track(state, target, dt)
    }
}

/// What a channel tells the controller besides the measurement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Told<T, const U: usize> {
    /// The actuator's limits, if the controller is to know them.
    pub input_limits: Option<SVector<T, U>>,
    /// Whether this step's measurement is missing and the controller is to hold.
    pub missing: bool,
}

impl<T: Real, const U: usize> Step<T, U> {
    /// The loop's view of an nfcore step report.
    pub fn of<const P: usize>(report: &nfcore::StepReport<'_, T, Const<U>, Const<P>>) -> Self {
        Self {
            u: *report.u,
            sigma: *report.sigma,
            in_deadzone: report.in_deadzone,
            supervised: report.supervisor.intervened(),
            adapted: report.adapted,
            projected: report.projected,
            lyapunov: report.lyapunov,
        }
    }
}

/// The parameter norms of each subsystem of `parameters`, NaN for a missing one.
pub fn norms<T, M, const U: usize>(parameters: &nfcore::Parameters<T, Const<U>, M>) -> [[T; 3]; U]
where
    T: Real,
    M: nalgebra::Dim,
    Const<U>: nalgebra::DimMul<Const<U>>,
    nalgebra::DefaultAllocator: nalgebra::allocator::Allocator<M, Const<U>>
        + nalgebra::allocator::Allocator<M, nalgebra::DimProd<Const<U>, Const<U>>>,
{
    core::array::from_fn(|i| {
        let nan = T::zero() / T::zero();
        let (c, a, w) = parameters.norms(i).unwrap_or((nan, nan, nan));
        [c, a, w]
    })
}

/// What stands between the plant and the controller.
pub trait Channel<T: Real, const N: usize, const U: usize> {
    /// Writes the measurement of the true state `x` at time `t` into `out`; returns whether it is present
    /// (`out` holds NaN while it is missing).
    fn measure(&mut self, t: T, x: &SVector<T, N>, out: &mut SVector<T, N>) -> bool;

    /// Writes the input the plant receives for the command `u` into `out`; returns whether the actuator
    /// limited it. Called once per step.
    fn actuate(&mut self, u: &SVector<T, U>, out: &mut SVector<T, U>) -> bool;

    /// What the controller is told: the limits (for saturation-aware adaptation) and whether to hold when the
    /// measurement is missing. The ideal channel tells nothing.
    fn tells(&self) -> (Option<SVector<T, U>>, bool) {
        (None, false)
    }
}

/// The ideal channel of the paper: exact measurements, the commanded input applied.
#[derive(Clone, Copy, Debug, Default)]
pub struct Ideal;

impl<T: Real, const N: usize, const U: usize> Channel<T, N, U> for Ideal {
    fn measure(&mut self, _t: T, x: &SVector<T, N>, out: &mut SVector<T, N>) -> bool {
        *out = *x;
        true
    }

    fn actuate(&mut self, u: &SVector<T, U>, out: &mut SVector<T, U>) -> bool {
        *out = *u;
        false
    }
}

#[cfg(feature = "alloc")]
impl<T: Real, const N: usize, const U: usize> Channel<T, N, U> for crate::faults::FaultChannel<T> {
    fn measure(&mut self, t: T, x: &SVector<T, N>, out: &mut SVector<T, N>) -> bool {
        crate::faults::FaultChannel::measure(self, t, x.as_slice(), out.as_mut_slice())
    }

    fn actuate(&mut self, u: &SVector<T, U>, out: &mut SVector<T, U>) -> bool {
        crate::faults::FaultChannel::actuate(self, u.as_slice(), out.as_mut_slice())
    }

    fn tells(&self) -> (Option<SVector<T, U>>, bool) {
        let faults = self.faults();
        let limits = faults
            .saturation_aware
            .then(|| SVector::from_fn(|i, _| faults.u_max.get(i).copied().unwrap_or_else(|| T::one() / T::zero())));
        (limits, faults.hold_missing)
    }
}

/// The length of a run and of its tail.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Horizon<T> {
    /// Control period and integration step, s.
    pub dt: T,
    /// Control steps.
    pub steps: u64,
    /// The tail statistics cover the last `window` seconds.
    pub window: T,
}

/// The plant of a run: `plant`, replaced by `loaded` from the time `t` of a payload step.
#[derive(Clone, Copy, Debug)]
pub struct Plants<'a, Pl, T> {
    /// The plant at the start.
    pub plant: &'a Pl,
    /// `(t, loaded)`: the plant from `t` on.
    pub payload: Option<(T, &'a Pl)>,
}

/// How a run ended: its statistics, the plant's last state and, if it stopped early, the step and the error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome<T, const N: usize, const U: usize> {
    /// The statistics of the steps taken.
    pub summary: Summary<T, U>,
    /// The plant's state after the last step completed (the initial state if none did).
    pub state: SVector<T, N>,
    /// `(k, error)` of the step that stopped the run early.
    pub stop: Option<(u64, Error)>,
}

/// Runs `controller` on `plants` from `x` over `horizon`, tracking `reference` through `channel`; `observe` sees
/// every completed step with the controller after it. A measurement that is missing is replaced by the last one
/// present (the first measurement by the true initial state), so the controller never sees NaN.
///
/// The plant's state has `N = U·P` entries ordered `(y_1, …, y_1^(P−1), y_2, …)`.
#[allow(clippy::too_many_arguments)]
pub fn run_with<T, C, Pl, R, Ch, const N: usize, const U: usize, const P: usize>(
    controller: &mut C,
    plants: Plants<'_, Pl, T>,
    reference: &R,
    mut x: SVector<T, N>,
    horizon: Horizon<T>,
    channel: &mut Ch,
    mut observe: impl FnMut(&Sample<T, N, U>, &C),
) -> Outcome<T, N, U>
where
    T: Real,
    C: Tracker<T, P, U>,
    Pl: Plant<T, N, U>,
    R: Reference<T, U>,
    Ch: Channel<T, N, U>,
{
    let dt = horizon.dt;
    let mut statistics = Statistics::<T, U>::new(dt, horizon.steps, horizon.window);
    // The plants do not change during the run: their parameters are checked once, the signals every step.
    let valid = plants
        .plant
        .validate()
        .and_then(|()| plants.payload.map_or(Ok(()), |(_, loaded)| loaded.validate()));
    if let Err(error) = valid {
        return Outcome {
            summary: statistics.finish(Some(T::zero())),
            state: x,
            stop: Some((0, error)),
        };
    }
    let mut measured = SVector::<T, N>::zeros();
    let mut held = x;
    let mut applied = SVector::<T, U>::zeros();
    let (input_limits, hold_missing) = channel.tells();
    for k in 0..horizon.steps {
        let t = T::lit(k as f64) * dt;
        let present = channel.measure(t, &x, &mut measured);
        if present {
            held = measured;
        }
        let told = Told {
            input_limits,
            missing: hold_missing && !present,
        };
        let state = SMatrix::<T, P, U>::from_fn(|r, c| held.get(c * P + r).copied().unwrap_or_else(T::zero));
        let (trajectory, feedforward) = reference.target::<P>(t);
        let target = Target {
            trajectory,
            feedforward,
        };
        let step = match controller.track_with(&state, &target, dt, &told) {
            Ok(step) => step,
            Err(error) => {
                return Outcome {
                    summary: statistics.finish(Some(t)),
                    state: x,
                    stop: Some((k, error)),
                };
            }
        };
        let saturated = channel.actuate(&step.u, &mut applied);
        let y_d = SVector::<T, U>::from_fn(|i, _| target.trajectory.get((0, i)).copied().unwrap_or_else(T::zero));
        let error = SVector::<T, U>::from_fn(|i, _| x.get(i * P).copied().unwrap_or_else(T::zero) - y_d[i]);
        statistics.record(
            t,
            &error,
            &step.u,
            StepFlags {
                in_deadzone: step.in_deadzone,
                supervised: step.supervised,
                projected: step.projected as u64,
                saturated,
            },
        );
        let trajectory = SMatrix::<T, N, 1>::from_fn(|r, _| target.trajectory.get(r).copied().unwrap_or_else(T::zero));
        observe(
            &Sample {
                k,
                t,
                x,
                measured,
                y_d,
                target: (trajectory, target.feedforward),
                u: step.u,
                applied,
                saturated,
                step,
            },
            controller,
        );
        let plant = match plants.payload {
            Some((from, loaded)) if t >= from => loaded,
            _ => plants.plant,
        };
        if let Err(error) = rk4_step_of_valid(plant, t, &mut x, &applied, dt) {
            return Outcome {
                summary: statistics.finish(Some(t)),
                state: x,
                stop: Some((k, error)),
            };
        }
    }
    Outcome {
        summary: statistics.finish(None),
        state: x,
        stop: None,
    }
}

/// Runs `controller` on `plant` from `x` for `steps` control periods of `dt`, tracking `reference` over the
/// ideal channel; the last `window` seconds form the tail statistics. `observe` sees every step.
///
/// # Errors
/// The error of the step that stopped the run: the controller's, or the plant step's when the state or the
/// input left the plant's ranges (the run diverged).
#[allow(clippy::too_many_arguments)]
pub fn run<T, C, Pl, R, const N: usize, const U: usize, const P: usize>(
    controller: &mut C,
    plant: &Pl,
    reference: &R,
    x: SVector<T, N>,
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
    let outcome = run_with(
        controller,
        Plants { plant, payload: None },
        reference,
        x,
        Horizon { dt, steps, window },
        &mut Ideal,
        |sample, _| observe(sample),
    );
    match outcome.stop {
        Some((_, error)) => Err(error),
        None => Ok(outcome.summary),
    }
}
