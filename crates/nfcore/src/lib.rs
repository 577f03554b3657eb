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
//!
//! ## In a firmware control loop
//!
//! With `Const` sizes a [`Controller`] is a plain value of fixed size: no allocator is involved, so it can live in
//! the stack frame of `main` (or in a `static`) and be stepped at every control period. A loop in the shape of
//! firmware, with a small design built inline: one subsystem of order 2, three labels on each of (x, ẋ), 9 rules,
//! on the double integrator `ẍ = u` as a stand-in for the plant.
//!
//! ```
//! use nalgebra::{Const, Matrix2, SMatrix, U1, U2, Vector1, Vector2};
//! use nfcore::riccati::{companion, input_vector, solve};
//! use nfcore::{
//!     Bounds, Controller, Design, Gains, GridRuleBase, Membership, Parameters, Projection, Reference, Settings,
//!     Shape, Supervisor,
//! };
//!
//! /// One subsystem (N = 1) of order 2 (P = 2), 2 rule inputs, 3 + 3 labels, 9 rules.
//! type Tracker = Controller<f32, U1, U2, U2, Const<6>, Const<9>>;
//!
//! fn design() -> nfcore::Result<Tracker> {
//!     let shape = Shape::TypeIII { b: 2.0 };
//!     let mut labels = [Membership::Gaussian { centre: 0.0, width: 1.0 }; 3];
//!     for (label, centre) in labels.iter_mut().zip([-0.5, 0.0, 0.5]) {
//!         *label = Membership::lr(centre, 0.5, 0.5, shape)?;
//!     }
//!     let rule_base = GridRuleBase::new(&[0, 1], &[&labels, &labels])?;
//!     let alpha = Vector2::new(25.0, 10.0); // s² + 10 s + 25: both error poles at −5
//!     let riccati = solve(&companion(&alpha)?, &input_vector(U2), &(Matrix2::identity() * 10.0), 0.5)?;
//!     let settings = Settings {
//!         bounds: Bounds { centres: 20.0, spreads: 5.0, credits: 2.0, boundary_layer: 0.05 },
//!         deadzone: 0.01,
//!         supervisor: Supervisor::SymmetricPositiveDefinite { delta: 0.1 },
//!         projection: Projection::Componentwise,
//!         symmetric: false,
//!         adapt_spreads: false,
//!     };
//!     let gains = Gains { centres: Vector1::new(20.0), spreads: Vector1::new(1.0), credits: SMatrix::<f32, 1, 1>::new(0.5) };
//!     let design = Design::new(Vector1::new(rule_base), shape, alpha, Vector1::new(riccati.p), gains, settings)?;
//!     Controller::new(design, Parameters::from_slices(1, 9, &[0.0; 9], &[0.0; 9], &[0.0; 9])?)
//! }
//!
//! fn main() {
//!     // Built once at start-up, in this stack frame: a bad design is reported here, before the loop runs.
//!     let mut controller = design().expect("a feasible design");
//!     let dt = 1e-3_f32;
//!     let (mut x, mut v, mut t, mut error) = (0.0_f32, 0.0_f32, 0.0_f32, 0.0_f32);
//!     // Firmware loops for ever, once per timer tick; here 5 s at 1 kHz.
//!     for _ in 0..5000 {
//!         let (s, c) = (0.5 * t).sin_cos();
//!         let target = Reference {
//!             trajectory: SMatrix::<f32, 2, 1>::new(0.3 * s, 0.15 * c),
//!             feedforward: Vector1::new(-0.075 * s),
//!         };
//!         error = x - 0.3 * s;
//!         let u = match controller.step(&SMatrix::<f32, 2, 1>::new(x, v), &target, dt) {
//!             Ok(report) => report.u[0],
//!             // A non-finite measurement or a singular Ĝ: hold the plant safe and keep the loop alive.
//!             Err(_) => 0.0,
//!         };
//!         // Apply u for one period: here, integrate the stand-in plant.
//!         v += u * dt;
//!         x += v * dt;
//!         t += dt;
//!     }
//!     assert!(error.abs() < 0.01, "tracking error {error}");
//! }
//! ```
#![cfg_attr(not(any(test, feature = "std")), no_std)]
#![cfg_attr(not(test), warn(clippy::unwrap_used, clippy::expect_used, clippy::panic))]

#[cfg(feature = "alloc")]
extern crate alloc;

pub mod adaptation;
pub mod controller;
pub mod defaults;
pub mod defuzzifier;
pub mod design;
pub mod dims;
pub mod error;
mod estimate;
pub mod fsrca;
pub mod hinf;
#[cfg(feature = "alloc")]
pub mod init;
mod linalg;
mod lyapunov;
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
