//! # nfplants
//!
//! The two plants of section 7 of Tsai, Liu, Tseng and Lin, *A Stable Neuro-Fuzzy Controller for Output Tracking
//! in Composite Nonlinear Systems*, written once for firmware, benches and the Python bindings.
//!
//! - [`plant`]: the [`Plant`] trait, the affine plant class (1) `y^(p) = f(x) + G(x) u + v(x, t)`.
//! - [`rk4`]: one classic Runge-Kutta step with the input held over the step, and its checked form.
//! - [`checks`]: the ranges of states, inputs and parameters that keep the plants finite.
//! - [`perturb`]: parameter perturbations and payload steps for robustness runs.
//! - [`reference`](mod@reference): desired trajectories and their time derivatives ([`Reference`], [`Sinusoids`]).
//! - [`pendulum`]: the inverted pendulum (57).
//! - [`robot`]: the two-link planar robot (58)-(60).
//!
//! Everything is generic over the scalar (`nfcore::Real`: `f32` or `f64`), uses fixed-size nalgebra vectors and
//! never allocates or panics. Parameters follow docs/design.md §5 where the paper is silent or misprinted.
//!
//! ```
//! use nfplants::{InvertedPendulum, Reference, rk4_step};
//!
//! let pendulum = InvertedPendulum::<f64>::default();
//! let mut x = InvertedPendulum::<f64>::initial_state();
//! let reference = InvertedPendulum::<f64>::reference();
//! let dt = 1e-3;
//! for k in 0..100 {
//!     let t = k as f64 * dt;
//!     let u = nalgebra::Vector1::new(0.0);
//!     rk4_step(&pendulum, t, &mut x, &u, dt);
//! }
//! // Without control the pole falls away from the upright position.
//! assert!(x[0] < -core::f64::consts::PI / 60.0);
//! assert!((reference.derivative(0, 0.0)[0] - core::f64::consts::PI / 30.0).abs() < 1e-15);
//! ```
#![cfg_attr(not(any(test, feature = "std")), no_std)]

pub mod checks;
pub mod pendulum;
pub mod perturb;
pub mod plant;
pub mod reference;
pub mod rk4;
pub mod robot;

pub use pendulum::InvertedPendulum;
pub use perturb::{Perturb, Scaling};
pub use plant::Plant;
pub use reference::{Reference, Sinusoid, Sinusoids};
pub use rk4::{rk4_step, rk4_step_of_valid, try_rk4_step};
pub use robot::{GravityArm, TwoLinkRobot};
