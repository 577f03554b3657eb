//! # nffirmware
//!
//! The two experiments of §7 as a microcontroller runs them: the inverted pendulum (Fig. 10) and the two-link
//! robot (Fig. 12), each a controller built from its design file (`firmware/designs/*.toml`, turned into
//! fixed-size data by the build script: [`designs`]), the plant of [`nfplants`] integrated by
//! [`nfplants::rk4_step`], all in `f32` and without an allocator. A [`Clock`] times every controller step.
//!
//! The same code builds for the host, where it also runs in `f64`, so the firmware's figures can be checked
//! against the host's (nfpaper's own runs) and each bound stated from their difference.
#![cfg_attr(not(test), no_std)]

use nalgebra::{Const, SMatrix};
use nfcore::{Controller, Real, Reference, Result};
use nfpaper::{Step, Summary, Tracker, run};
use nfplants::{InvertedPendulum, TwoLinkRobot};

/// The design files as fixed-size data: `PENDULUM` and `ROBOT` (`nfcore::design_file::ControllerData`), with
/// their sizes as `PENDULUM_RULES` and so on.
pub mod designs {
    include!(concat!(env!("OUT_DIR"), "/designs.rs"));
}

/// The pendulum's controller, with the sizes of its design file.
pub type PendulumController<T> = Controller<
    T,
    Const<{ designs::PENDULUM_SUBSYSTEMS }>,
    Const<{ designs::PENDULUM_ORDER }>,
    Const<{ designs::PENDULUM_INPUTS }>,
    Const<{ designs::PENDULUM_LABELS }>,
    Const<{ designs::PENDULUM_RULES }>,
>;
/// The robot's controller, with the sizes of its design file.
pub type RobotController<T> = Controller<
    T,
    Const<{ designs::ROBOT_SUBSYSTEMS }>,
    Const<{ designs::ROBOT_ORDER }>,
    Const<{ designs::ROBOT_INPUTS }>,
    Const<{ designs::ROBOT_LABELS }>,
    Const<{ designs::ROBOT_RULES }>,
>;

/// The seed of the random initial centres in both design files (the host reproduction's first run).
pub const SEED: u64 = 0;
/// The control steps of one run: 20 s at 1 kHz, as both experiments of §7.
pub const STEPS: u64 = 20_000;
/// The window of the tail statistics, s: the last 5 s, after the adaptation transient.
pub const TAIL: f64 = 5.0;

/// What a run must reproduce: the host's `f64` RMS errors per output, and how far the firmware may lie from them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bound<const U: usize> {
    /// The host's RMS tracking error over the last [`TAIL`] seconds, rad.
    pub tail_rms: [f32; U],
    /// The host's RMS tracking error over the whole run, rad.
    pub rms: [f32; U],
    /// The largest distance from either, rad.
    pub tolerance: f32,
}

/// The pendulum (seed 0): the host's `f64` run of `nfpaper::pendulum`.
///
/// On the host the `f32` runs built from the design file and the `f64` runs of nfpaper, seeds 0-4, differ by at
/// most 1.5e-7 rad in the tail RMS and 3.3e-7 rad in the whole-run RMS; 1e-4 leaves a margin of over 300 for the
/// target's `libm` and its rounding order, and is still 0.2 % of the tail error: a firmware that adapted
/// differently would miss it.
pub const PENDULUM: Bound<1> = Bound {
    tail_rms: [0.048_599],
    rms: [0.143_696],
    tolerance: 1e-4,
};

/// The robot (seed 0, d₀ = 0.01): the host's `f64` run of `nfpaper::robot`, joints 1 and 2.
///
/// On the host the `f32` runs built from the design file and the `f64` runs of nfpaper, seeds 0-4, differ by at
/// most 7.0e-5 rad in any RMS error of either joint (seed 0: 2.0e-5): the 256 rules adapt over 20 s and the
/// rounding of f32 accumulates. 1e-3 leaves a margin of 14 over the worst seed and 50 over seed 0, and is 1.4 %
/// of the smaller tail error, while the tail errors of different seeds lie 0.005 to 0.09 rad apart.
pub const ROBOT: Bound<2> = Bound {
    tail_rms: [0.069_547, 0.102_591],
    rms: [0.369_864, 0.322_812],
    tolerance: 1e-3,
};

impl<const U: usize> Bound<U> {
    /// Whether a run meets the bound: every step taken and each RMS error within the tolerance (a NaN fails).
    pub fn accepts(&self, summary: &Summary<f32, U>) -> bool {
        let near =
            |found: &[f32; U], host: &[f32; U]| found.iter().zip(host).all(|(&f, &h)| (f - h).abs() <= self.tolerance);
        summary.steps == STEPS && near(&summary.rms_error_tail, &self.tail_rms) && near(&summary.rms_error, &self.rms)
    }
}

/// A free-running counter that times the controller steps: on the target the SysTick timer, which QEMU advances
/// by a fixed number of ticks per instruction when run with `-icount`.
pub trait Clock {
    /// The counter now.
    fn now(&mut self) -> u32;
    /// The ticks from `start` to now, for an interval shorter than the counter's wrap.
    fn since(&mut self, start: u32) -> u32;
}

/// No clock: every step takes zero ticks (the host).
impl Clock for () {
    fn now(&mut self) -> u32 {
        0
    }
    fn since(&mut self, _: u32) -> u32 {
        0
    }
}

/// The ticks the controller steps took.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Cost {
    /// Steps timed.
    pub steps: u64,
    /// Ticks of all steps.
    pub total: u64,
    /// Ticks of the longest step.
    pub max: u32,
    /// Ticks of the shortest step.
    pub min: u32,
    /// The index of the longest step (the first of equal ones), counted from 0.
    pub longest: u64,
}

impl Cost {
    fn add(&mut self, ticks: u32) {
        self.min = if self.steps == 0 { ticks } else { self.min.min(ticks) };
        if ticks > self.max {
            self.longest = self.steps;
        }
        self.max = self.max.max(ticks);
        self.total += u64::from(ticks);
        self.steps += 1;
    }
}

/// A controller whose every step is timed by a [`Clock`].
pub struct Timed<'a, C, K> {
    controller: &'a mut C,
    clock: K,
    cost: Cost,
}

/// [`Tracker`] for a timed controller of fixed sizes (nalgebra resolves the storage of concrete sizes only).
macro_rules! timed_tracker {
    ($controller:ident, $order:expr, $subsystems:expr) => {
        impl<T: Real, K: Clock> Tracker<T, { $order }, { $subsystems }> for Timed<'_, $controller<T>, K> {
            fn track(
                &mut self,
                state: &SMatrix<T, { $order }, { $subsystems }>,
                target: &Reference<T, Const<{ $order }>, Const<{ $subsystems }>>,
                dt: T,
            ) -> Result<Step<T, { $subsystems }>> {
                let start = self.clock.now();
                let step = self
                    .controller
                    .step(state, target, dt)
                    .map(|report| Step::of(&report));
                let ticks = self.clock.since(start);
                self.cost.add(ticks);
                step
            }

            fn norms(&self) -> [[T; 3]; { $subsystems }] {
                nfpaper::closed_loop::norms(self.controller.parameters())
            }
        }
    };
}

timed_tracker!(
    PendulumController,
    designs::PENDULUM_ORDER,
    designs::PENDULUM_SUBSYSTEMS
);
timed_tracker!(RobotController, designs::ROBOT_ORDER, designs::ROBOT_SUBSYSTEMS);

/// The pendulum's control loop: [`STEPS`] steps of `controller` on the plant of §7 from its initial state, each
/// controller step timed by `clock`.
///
/// Never inlined, so that the firmware's call graph has it as a root: `scripts/firmware` checks which panics
/// are reachable from it.
///
/// # Errors
/// The controller's errors ([`nfcore::Error::NonFinite`] if the loop diverged).
#[inline(never)]
pub fn pendulum_loop<T: Real>(
    controller: &mut PendulumController<T>,
    clock: impl Clock,
) -> Result<(Summary<T, 1>, Cost)> {
    let mut timed = Timed {
        controller,
        clock,
        cost: Cost::default(),
    };
    let summary = run(
        &mut timed,
        &InvertedPendulum::default(),
        &InvertedPendulum::reference(),
        InvertedPendulum::initial_state(),
        T::lit(nfpaper::pendulum::DT),
        STEPS,
        T::lit(TAIL),
        |_| {},
    )?;
    Ok((summary, timed.cost))
}

/// The robot's control loop, as [`pendulum_loop`].
///
/// # Errors
/// The controller's errors.
#[inline(never)]
pub fn robot_loop<T: Real>(controller: &mut RobotController<T>, clock: impl Clock) -> Result<(Summary<T, 2>, Cost)> {
    let mut timed = Timed {
        controller,
        clock,
        cost: Cost::default(),
    };
    let summary = run(
        &mut timed,
        &TwoLinkRobot::default(),
        &TwoLinkRobot::reference(),
        TwoLinkRobot::initial_state(),
        T::lit(nfpaper::robot::DT),
        STEPS,
        T::lit(TAIL),
        |_| {},
    )?;
    Ok((summary, timed.cost))
}

/// The pendulum from its design file, in `T`.
///
/// # Errors
/// The design's errors (none for the committed file) and [`pendulum_loop`]'s.
#[inline(never)] // The controller lives in this frame only while the run lasts.
pub fn pendulum<T: Real>(clock: impl Clock) -> Result<(Summary<T, 1>, Cost)> {
    // Stepped where it was built (no copy out of the `Result`): the robot's is 15.7 KB of a 64 KiB RAM.
    let mut built = designs::PENDULUM.controller::<T>();
    pendulum_loop(built.as_mut().map_err(|error| *error)?, clock)
}

/// The robot from its design file, in `T`.
///
/// # Errors
/// The design's errors (none for the committed file) and [`robot_loop`]'s.
#[inline(never)]
pub fn robot<T: Real>(clock: impl Clock) -> Result<(Summary<T, 2>, Cost)> {
    // Stepped where it was built (no copy out of the `Result`): the robot's is 15.7 KB of a 64 KiB RAM.
    let mut built = designs::ROBOT.controller::<T>();
    robot_loop(built.as_mut().map_err(|error| *error)?, clock)
}

#[cfg(test)]
mod tests;
