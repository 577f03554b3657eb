//! # nfpaper
//!
//! The two experiments of §7 of Tsai, Liu, Tseng and Lin, set up once so that the firmware loop, the benches and
//! the tests run exactly the same controller on exactly the same plant.
//!
//! - [`pendulum`]: the inverted pendulum of Fig. 10 (no heap: it runs on a microcontroller).
//! - [`robot`]: the two-link robot of Fig. 12 (its initial credits need the `alloc` least-squares fit).
//! - [`closed_loop`]: the loop of Fig. 7 with a reproduction's statistics.
//! - [`rng`]: the seeded generator of the random initial centres.
#![cfg_attr(not(any(test, feature = "std")), no_std)]

#[cfg(feature = "alloc")]
extern crate alloc;

pub mod closed_loop;
pub mod pendulum;
pub mod rng;
pub mod robot;

pub use closed_loop::{Sample, Step, Summary, Tracker, run};
