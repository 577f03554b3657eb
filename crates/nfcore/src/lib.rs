//! # nfcore
//!
//! The stable adaptive neuro-fuzzy tracking controller of Tsai, Liu, Tseng and Lin, *A Stable Neuro-Fuzzy
//! Controller for Output Tracking in Composite Nonlinear Systems*, as a `no_std`, heap-free library.
//!
//! - [`membership`]: LR membership functions (12)-(14), Gaussian and sigmoid labels.
//! - [`rule_base`]: grid rule bases with the product T-norm.
//! - [`riccati`]: the Riccati design (35): the stabilising `P`, the smallest feasible attenuation level γ*.
//!
//! Every computation is generic over the scalar ([`Real`]: `f32` or `f64`) and over nalgebra dimensions:
//! `Const<N>` sizes need no allocator, `Dyn` sizes need the `alloc` feature (`std` implies it).
#![cfg_attr(not(any(test, feature = "std")), no_std)]

pub mod dims;
pub mod error;
pub mod membership;
pub mod real;
pub mod riccati;
pub mod rule_base;

pub use error::{Error, Result};
pub use membership::{LrSet, Membership, Shape};
pub use real::Real;
pub use rule_base::GridRuleBase;
