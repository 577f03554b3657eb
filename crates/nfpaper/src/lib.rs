//! # nfpaper
//!
//! The two experiments of §7 of Tsai, Liu, Tseng and Lin, set up once so that the firmware loop, the benches and
//! the tests run exactly the same controller on exactly the same plant.
//!
//! - [`pendulum`]: the inverted pendulum of Fig. 10 (no heap: it runs on a microcontroller).
//! - [`robot`]: the two-link robot of Fig. 12 (its initial credits need the `alloc` least-squares fit).
//! - [`closed_loop`]: the loop of Fig. 7, over an ideal or a faulty channel, with a payload step.
//! - [`summary`]: the statistics of a run (one implementation for the native loop and a loop driven from
//!   Python).
//! - [`faults`] (with `alloc`): measurement noise, quantisation, dropouts, delay, saturation and rate limits.
//! - [`runtime`] (with `alloc`): a runtime-sized controller driven by the same loop.
//! - [`rng`]: the seeded generator of the random initial centres and of the noise.
#![cfg_attr(not(any(test, feature = "std")), no_std)]

#[cfg(feature = "alloc")]
extern crate alloc;

pub mod closed_loop;
#[cfg(feature = "alloc")]
pub mod faults;
pub mod pendulum;
pub mod rng;
pub mod robot;
#[cfg(feature = "alloc")]
pub mod runtime;
mod setup;
pub mod summary;

pub use closed_loop::{Channel, Horizon, Ideal, Outcome, Plants, Sample, Step, Told, Tracker, run, run_with};
pub use summary::{Statistics, StepFlags, Summary};

/// The tail statistics of both experiments cover the last 5 s.
pub const WINDOW: f64 = 5.0;

/// The number of control steps of `duration` s at `dt`, rounded to the nearest (no `f64::round` without std).
pub fn steps(duration: f64, dt: f64) -> u64 {
    (duration / dt + 0.5) as u64
}
