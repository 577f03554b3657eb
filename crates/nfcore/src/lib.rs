//! # nfcore
//!
//! The stable adaptive neuro-fuzzy tracking controller of Tsai, Liu, Tseng and Lin, *A Stable Neuro-Fuzzy
//! Controller for Output Tracking in Composite Nonlinear Systems*, as a `no_std`, heap-free library.
//!
//! - [`membership`]: LR membership functions (12)-(14), Gaussian and sigmoid labels.
//! - [`rule_base`]: grid rule bases with the product T-norm; [`grid`]: their derived sizes and evenly spaced
//!   labels ([`Membership::evenly_spaced`]).
//! - [`design`], [`parameters`], [`controller`]: the decoupling control law (32) with its design kept apart from
//!   the learned parameters; [`supervisor`]: the nonsingularity supervisor; [`adaptation`]: the deadzone law
//!   (34)-(39) with projection.
//! - [`builder`]: a design by named arguments, with the defaults of [`defaults`] (the same as Python's);
//!   [`telemetry`]: an owned, `Copy` record of a step.
//! - [`design_file`]: design and controller files (TOML, with the `design-file` feature) and their fixed-size form
//!   for a firmware without a heap.
//! - [`init`] (with `alloc`): initial credits by least squares (§6.2).
//! - [`riccati`]: the Riccati design (35), the stabilising `P`; [`hinf`]: the smallest feasible attenuation
//!   level γ*.
//! - [`fsrca`]: the standalone FS-RCA fuzzy system: two-stage rule credits, LMOM implication (15)-(16) and the
//!   centre-average defuzzifier (10); [`defuzzifier`]: the centre-of-area (9) and max-criterion (11) ones.
//! - [`hurwitz`]: whether α_i makes the error dynamics (24) stable, naming the offending root.
//! - [`step_options`]: the step's extensions beyond the paper, a saturating actuator and a missing measurement.
//! - [`limits`]: the ceilings on sizes, checked before anything is allocated.
//! - [`dims`]: sizes as nalgebra dimensions, `Const` or `Dyn`, and the allocator bound they need.
//! - [`real`]: the scalar type, `f32` or `f64`; [`error`]: the crate's one error type.
//! - Internal: `estimate`, layer 3 (§4.2), the estimates f̂_i, Ĝ_ij and the regressor; `linalg`, the small
//!   in-place kernels of the control path; `lyapunov`, the Lyapunov equation under (35) and γ*.
//!
//! Every computation is generic over the scalar ([`Real`]: `f32` or `f64`) and over nalgebra dimensions:
//! `Const<N>` sizes need no allocator, `Dyn` sizes need the `alloc` feature (`std` implies it). nalgebra is
//! re-exported as [`nalgebra`] (`nfcore::nalgebra::Vector2`), so its version always matches.
//!
//! ## A controller
//!
//! [`Design::builder`] takes the two arguments every design has, the rule base and α of (24), then named
//! arguments; [`DesignBuilder::controller`] validates the design (solving the Riccati design (35) from α, `Q`
//! and ρ unless `P` is given) and starts from [`Parameters::initial`]. The sizes come from the arguments: α's
//! length is the order, the rule base fixes the inputs, labels and rules; [`controller_type!`] names the type
//! with each size spelled out and the label total and rule count derived:
//!
//! ```
//! use nfcore::nalgebra::Vector2;
//! use nfcore::{Design, GridRuleBase, Membership, Shape};
//!
//! // Controller<f64, Const<1>, Const<2>, Const<2>, Const<10>, Const<25>>, sizes named.
//! type Tracker = nfcore::controller_type!(f64, subsystems = 1, order = 2, labels = [5, 5]);
//!
//! let labels: [Membership<f64>; 5] = Membership::evenly_spaced(-0.8, 0.8, Shape::TypeIII { b: 2.0 })?;
//! let controller: Tracker = Design::builder(GridRuleBase::new(&[0, 1], &[&labels, &labels])?, Vector2::new(4.0, 4.0))
//!     .q(1.0)
//!     .gain_centres(20.0).gain_spreads(5.0).gain_credits(0.5)
//!     .bound_centres(15.0).bound_spreads(6.0).bound_credits(2.0)
//!     .deadzone(0.001)
//!     .controller()?;
//! assert_eq!(controller.design().rules(), 25);
//! # Ok::<(), nfcore::Error>(())
//! ```
//!
//! The defaults ([`defaults`]): `Q = 10 I`, ρ = 0.5, ε* = 0.05, δ = 0.1, the consequent TYPE III with `b = 2`,
//! the credits starting at ω_ii = 0 (Ĝ = I) and the spreads θa not adapted. On the README's plant
//! (`cargo run -p nfcore --example readme_plant`, RMS error over the last 5 s of 30 s) these give 0.0086 rad,
//! against 0.0154 rad with adapted spreads, 0.0465 rad with ω_ii = 1 and 0.0618 rad with both (the values the
//! Python binding used before): the credits learn the plant's gain faster from 0 than they unlearn a wrong 1,
//! and a fixed θa leaves one block fewer to learn from the same evidence.
//!
//! Order and inputs cannot be swapped silently: the builder takes the order from α and the inputs from the
//! rule base, so a type that swaps two different sizes does not compile (and where they are equal, the swap
//! changes nothing):
//!
//! ```compile_fail
//! use nfcore::nalgebra::{Const, Matrix2, U2, U4};
//! use nfcore::{Controller, Design, GridRuleBase, Membership};
//!
//! // Two subsystems of order 2 with a 4-input rule base, but the type says order 4 and 2 inputs.
//! let label = [Membership::gaussian(0.0, 1.0)?];
//! let rule_base = GridRuleBase::new(&[0, 1, 2, 3], &[&label, &label, &label, &label])?;
//! let c: Controller<f64, U2, U4, U2, Const<4>, Const<1>> = Design::builder(rule_base, Matrix2::repeat(4.0))
//!     .gain_centres(1.0).gain_spreads(1.0).gain_credits(1.0)
//!     .bound_centres(1.0).bound_spreads(1.0).bound_credits(1.0).deadzone(0.0)
//!     .controller()?;
//! # Ok::<(), nfcore::Error>(())
//! ```
//!
//! ## Generic code
//!
//! A function generic over every size writes the dimension bounds and the one allocator bound,
//! [`ControllerAllocator`], which stands for all the storage a controller needs (nalgebra's `DefaultAllocator`
//! implements it for every `Const` size, and for `Dyn` with `alloc`). Without it the compiler lists the missing
//! `Allocator<…>` bounds one by one and never names this trait:
//!
//! ```
//! use nfcore::nalgebra::{DefaultAllocator, Dim, DimMul, OMatrix};
//! use nfcore::{Controller, ControllerAllocator, Real, Reference};
//!
//! /// Steps `controller` until it leaves the deadzone, at most `limit` times; the steps taken.
//! fn settle<T, N, P, K, L, M>(
//!     controller: &mut Controller<T, N, P, K, L, M>,
//!     x: &OMatrix<T, P, N>,
//!     reference: &Reference<T, P, N>,
//!     limit: usize,
//! ) -> nfcore::Result<usize>
//! where
//!     T: Real,
//!     N: DimMul<N>,
//!     P: Dim,
//!     K: Dim,
//!     L: Dim,
//!     M: Dim,
//!     DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
//! {
//!     for k in 0..limit {
//!         if !controller.step(x, reference, T::lit(1e-3))?.in_deadzone {
//!             return Ok(k + 1);
//!         }
//!     }
//!     Ok(limit)
//! }
//! ```
//!
//! Code for one fixed size needs none of this: name the type with [`controller_type!`] and only `T: Real`
//! (or a concrete `f32`) remains.
//!
//! ## `no_std` and thumb targets
//!
//! Depend on the crate with `default-features = false`:
//!
//! ```toml
//! [dependencies]
//! nfcore = { version = "0.1", default-features = false }
//! ```
//!
//! The default `std` feature turns on `std` in nalgebra and num-traits, and a `thumbv7em-none-eabihf` build
//! then stops in num-traits with ``error[E0463]: can't find crate for `std` ``. Use nalgebra through
//! `nfcore::nalgebra`; a direct `nalgebra` dependency needs `default-features = false, features = ["libm"]`
//! for the same reason.
//!
//! ## In a firmware control loop
//!
//! With `Const` sizes a [`Controller`] is a plain value of fixed size: no allocator is involved. Build it at
//! start-up and own it in `main`'s stack frame: no `static`, no `Option` or cell, no `unsafe`, and nothing in
//! `.data` or `.bss` (the controller is `size_of::<Tracker>()` bytes of stack: about 1 kB for the README's
//! 25-rule controller in `f32` on thumbv7em). A controller stepped from an interrupt handler lives in a
//! `static CONTROLLER: critical_section::Mutex<RefCell<Option<Tracker>>>` instead (the `firmware_interrupt`
//! example), which puts it in `.data`: its size in RAM, and as much flash for the initial image.
//! [`StepReport::telemetry`] copies a step's report into an owned, `Copy` [`Telemetry`] (e, f̂, Ĝ, r, u, σ, V,
//! the deadzone, the supervisor) to log or send while the controller steps on. A loop in the shape of firmware
//! (the `firmware_loop` example is the same with the README's plant): one subsystem of order 2, three labels on
//! each of (x, ẋ), 9 rules, on the double integrator `ẍ = u` as a stand-in for the plant.
//!
//! ```
//! use nfcore::nalgebra::{ComplexField, Vector1, Vector2};
//! use nfcore::{Design, GridRuleBase, Membership, Reference, Shape, Telemetry};
//!
//! /// One subsystem of order 2, 2 rule inputs of 3 labels each: 6 labels, 9 rules.
//! type Tracker = nfcore::controller_type!(f32, subsystems = 1, order = 2, labels = [3, 3]);
//!
//! fn design() -> nfcore::Result<Tracker> {
//!     let labels: [Membership<f32>; 3] = Membership::evenly_spaced(-0.5, 0.5, Shape::TypeIII { b: 2.0 })?;
//!     // s² + 10 s + 25: both error poles at −5 (with the default Q = 10 I, γ* = sqrt(10/96) = 0.32 < ρ = 0.5).
//!     Design::builder(GridRuleBase::new(&[0, 1], &[&labels, &labels])?, Vector2::new(25.0, 10.0))
//!         .gain_centres(20.0).gain_spreads(1.0).gain_credits(0.5)
//!         .bound_centres(20.0).bound_spreads(5.0).bound_credits(2.0)
//!         .deadzone(0.01)
//!         .controller()
//! }
//!
//! fn main() {
//!     // Built once at start-up, in this stack frame: a bad design is reported here, before the loop runs.
//!     let mut controller = design().expect("a feasible design");
//!     let dt = 1e-3_f32;
//!     let (mut x, mut v, mut t) = (0.0_f32, 0.0_f32, 0.0_f32);
//!     let mut last = Telemetry::<f32, 1, 2>::default();
//!     // Firmware loops for ever, once per timer tick; here 5 s at 1 kHz.
//!     for _ in 0..5000 {
//!         let (s, c) = ComplexField::sin_cos(0.5 * t); // libm under `no_std`
//!         let target = Reference {
//!             trajectory: Vector2::new(0.3 * s, 0.15 * c),
//!             feedforward: Vector1::new(-0.075 * s),
//!         };
//!         let u = match controller.step(&Vector2::new(x, v), &target, dt) {
//!             Ok(report) => {
//!                 last = report.telemetry();
//!                 report.u[0]
//!             }
//!             // A non-finite measurement or a singular Ĝ: hold the plant safe and keep the loop alive.
//!             Err(_) => 0.0,
//!         };
//!         // Apply u for one period: here, integrate the stand-in plant.
//!         v += u * dt;
//!         x += v * dt;
//!         t += dt;
//!     }
//!     let error = last.error[(0, 0)];
//!     assert!(error.abs() < 0.01, "tracking error {error}");
//!     // The law (32) as recorded: u = Ĝ⁻¹ (f̂ + r).
//!     assert!((last.u[0] - (last.f_hat[0] + last.r[0]) / last.g_hat[(0, 0)]).abs() < 1e-4);
//! }
//! ```
#![cfg_attr(not(any(test, feature = "std")), no_std)]
#![cfg_attr(not(test), warn(clippy::unwrap_used, clippy::expect_used, clippy::panic))]

#[cfg(feature = "alloc")]
extern crate alloc;

pub mod adaptation;
mod aligned;
pub mod builder;
pub mod controller;
pub mod defaults;
pub mod defuzzifier;
pub mod design;
pub mod design_file;
pub mod dims;
pub mod error;
mod estimate;
#[cfg(feature = "std")]
mod exp;
pub mod fsrca;
pub mod grid;
pub mod hinf;
pub mod hurwitz;
#[cfg(feature = "alloc")]
pub mod init;
pub mod limits;
mod linalg;
mod lyapunov;
pub mod membership;
pub mod parameters;
pub mod real;
pub mod riccati;
pub mod rule_base;
pub mod step_options;
pub mod supervisor;
pub mod telemetry;

/// nalgebra, the crate's matrix library, at the version its types use (`nfcore::nalgebra::Const`, …).
pub use nalgebra;

pub use adaptation::{Bounds, Deadzone, Projection};
pub use builder::DesignBuilder;
pub use controller::{Cascade, Controller, Counters, Reference, StepReport};
pub use design::{Design, Gains, Settings};
pub use dims::ControllerAllocator;
pub use error::{Error, Result};
pub use fsrca::{FuzzySystem, OutputGrid};
pub use membership::{LrSet, Membership, Shape};
pub use parameters::Parameters;
pub use real::Real;
pub use rule_base::GridRuleBase;
pub use step_options::{Hold, Saturation, StepOptions};
pub use supervisor::{Intervention, Supervisor};
pub use telemetry::Telemetry;
