//! # nfcore
//!
//! The stable adaptive neuro-fuzzy tracking controller of Tsai, Liu, Tseng and Lin, *A Stable Neuro-Fuzzy
//! Controller for Output Tracking in Composite Nonlinear Systems*, as a `no_std`, heap-free library.
//!
//! - [`membership`]: LR membership functions (12)-(14), Gaussian and sigmoid labels.
//! - [`rule_base`]: grid rule bases with the product T-norm.
//! - [`fsrca`]: the standalone FS-RCA fuzzy system: two-stage rule credits, LMOM implication (15)-(16),
//!   centre-average (10), centre-of-area (9) and max-criterion (11) defuzzifiers.
//!
//! Every computation is generic over the scalar ([`Real`]: `f32` or `f64`) and over nalgebra dimensions:
//! `Const<N>` sizes need no allocator, `Dyn` sizes need the `alloc` feature (`std` implies it).
#![cfg_attr(not(any(test, feature = "std")), no_std)]

pub mod dims;
pub mod error;
pub mod fsrca;
pub mod membership;
pub mod real;
pub mod rule_base;

pub use error::{Error, Result};
pub use fsrca::{FuzzySystem, OutputGrid};
pub use membership::{LrSet, Membership, Shape};
pub use real::Real;
pub use rule_base::GridRuleBase;
