//! # nfcore
//!
//! The stable adaptive neuro-fuzzy tracking controller of Tsai, Liu, Tseng and Lin, *A Stable Neuro-Fuzzy
//! Controller for Output Tracking in Composite Nonlinear Systems*, as a `no_std`, heap-free library.
//!
//! - [`membership`]: LR membership functions (12)-(14), Gaussian and sigmoid labels.
//! - [`rule_base`]: grid rule bases with the product T-norm.
//! - [`design`], [`parameters`], [`controller`]: the decoupling control law (32) with its design kept apart from
//!   the learned parameters; [`supervisor`]: the nonsingularity supervisor; [`adaptation`]: the deadzone law
//!   (34)-(39) with projection.
//! - [`init`] (with `alloc`): initial credits by least squares (§6.2).
//! - [`riccati`]: the Riccati design (35): the stabilising `P`, the smallest feasible attenuation level γ*.
//! - [`fsrca`]: the standalone FS-RCA fuzzy system: two-stage rule credits, LMOM implication (15)-(16),
//!   centre-average (10), centre-of-area (9) and max-criterion (11) defuzzifiers.
//!
//! Every computation is generic over the scalar ([`Real`]: `f32` or `f64`) and over nalgebra dimensions:
//! `Const<N>` sizes need no allocator, `Dyn` sizes need the `alloc` feature (`std` implies it).
#![cfg_attr(not(any(test, feature = "std")), no_std)]
#![cfg_attr(not(test), warn(clippy::unwrap_used, clippy::expect_used, clippy::panic))]

#[cfg(feature = "alloc")]
extern crate alloc;

pub mod adaptation;
pub mod controller;
pub mod design;
pub mod dims;
pub mod error;
pub mod fsrca;
#[cfg(feature = "alloc")]
pub mod init;
mod linalg;
pub mod membership;
pub mod parameters;
pub mod real;
pub mod riccati;
pub mod rule_base;
pub mod supervisor;

pub use adaptation::{Bounds, Deadzone, Projection};
pub use controller::{Cascade, Controller, Counters, Reference, StepReport};
pub use design::{Design, Gains, Settings};
pub use error::{Error, Result};
pub use fsrca::{FuzzySystem, OutputGrid};
pub use membership::{LrSet, Membership, Shape};
pub use parameters::Parameters;
pub use real::Real;
pub use rule_base::GridRuleBase;
pub use supervisor::{Intervention, Supervisor};
