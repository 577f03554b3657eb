//! The two-link robot experiment of §7 (Fig. 12), with the values of docs/design.md §5 where the paper's are
//! missing or infeasible.
//!
//! | setting | value | source |
//! |---|---|---|
//! | rule base | NB, NS, PS, PB on each of (q1, q̇1, q2, q̇2): 256 rules, shared by both joints | §7 |
//! | α_i | (100, 65) | §7 |
//! | Q_i, ρ | 10 I, 0.5 | §7 gives ρ = 0.01, infeasible (γ* = 0.0489) |
//! | R_1, R_2 | blockdiag(0.005 I, 3000 I, 2000 I), blockdiag(0.005 I, 2000 I, 3000 I) | §7 |
//! | M, ε* | abs(θc) ≤ 100, abs(ω) ≤ 2, a_LR fixed at 0; 0.05 | §7, docs/design.md §5 |
//! | initial | c_u uniform in (−50, 50); ω by minimum-norm least squares against the nominal G0 at 32 points over one 8 s period of (60); θc = ω_ii c_u | §6.2, §7 |
//! | d_0, δ | 0.01 (and 0.5 for Fig. 12's second run), 0.02 | docs/design.md §5 |

use nalgebra::{Const, Matrix2, SMatrix, U2, U4, Vector2};
use nfcore::riccati::subsystem_solutions;
use nfcore::{
    Bounds, Controller, Design, Gains, GridRuleBase, Membership, Parameters, Projection, Real, Result, Settings, Shape,
    Supervisor,
};

/// The robot controller: two subsystems of order 2, 4 inputs with 4 labels each, 256 rules.
pub type RobotController<T> = Controller<T, U2, U2, U4, Const<16>, Const<256>>;
/// Its design.
pub type RobotDesign<T> = Design<T, U2, U2, U4, Const<16>, Const<256>>;
/// Its learned parameters.
pub type RobotParameters<T> = Parameters<T, U2, Const<256>>;

impl<T: Real> crate::closed_loop::Tracker<T, 2, 2> for RobotController<T> {
    fn track(
        &mut self,
        state: &SMatrix<T, 2, 2>,
        target: &nfcore::Reference<T, U2, U2>,
        dt: T,
    ) -> Result<crate::closed_loop::Step<T, 2>> {
        let report = self.step(state, target, dt)?;
        Ok(crate::closed_loop::Step {
            u: *report.u,
            in_deadzone: report.in_deadzone,
            supervised: report.supervisor.intervened(),
        })
    }
}

/// α_i of (24) for both joints.
pub const ALPHA: [f64; 2] = [100.0, 65.0];
/// Q_i = 10 I of (35).
pub const Q: f64 = 10.0;
/// The attenuation level ρ: the paper's 0.01 is below γ* = 0.0489.
pub const RHO: f64 = 0.5;
/// The deadzones of Fig. 12's two runs.
pub const DEADZONES: [f64; 2] = [0.01, 0.5];
/// The control period, s.
pub const DT: f64 = 1e-3;
/// The run length, s.
pub const DURATION: f64 = 20.0;
/// Sample points of the least-squares initialisation, uniformly over one period of (60).
pub const FIT_POINTS: usize = 32;
/// The period of (60), s.
pub const PERIOD: f64 = 8.0;

/// The four labels of §7 on one input: NB, NS, PS, PB.
///
/// # Errors
/// None for these values.
pub fn labels<T: Real>() -> Result<[Membership<T>; 4]> {
    Ok([
        Membership::sigmoid_falling(T::lit(-1.0), T::lit(5.0))?,
        Membership::gaussian(T::lit(-0.6), T::one())?,
        Membership::gaussian(T::lit(0.6), T::one())?,
        Membership::sigmoid_rising(T::lit(1.0), T::lit(5.0))?,
    ])
}

/// The 256-rule base over (q1, q̇1, q2, q̇2).
///
/// # Errors
/// None for these values.
pub fn rule_base<T: Real>() -> Result<GridRuleBase<T, U4, Const<16>, Const<256>>> {
    let set = labels()?;
    GridRuleBase::new(&[0, 1, 2, 3], &[&set, &set, &set, &set])
}

/// The symmetric design with deadzone `deadzone`.
///
/// # Errors
/// None for these values.
pub fn design<T: Real>(deadzone: T) -> Result<RobotDesign<T>> {
    let alpha = SMatrix::<T, 2, 2>::from_fn(|r, _| T::lit(ALPHA[r]));
    let riccati = subsystem_solutions(&alpha, &(Matrix2::identity() * T::lit(Q)), T::lit(RHO))?;
    let rb = rule_base()?;
    Design::new(
        Vector2::new(rb.clone(), rb),
        Shape::TypeIII { b: T::lit(2.0) },
        alpha,
        riccati,
        Gains {
            centres: Vector2::new(T::lit(1.0 / 0.005), T::lit(1.0 / 0.005)),
            spreads: Vector2::new(T::one(), T::one()),
            credits: Matrix2::new(
                T::lit(1.0 / 3000.0),
                T::lit(1.0 / 2000.0),
                T::lit(1.0 / 2000.0),
                T::lit(1.0 / 3000.0),
            ),
        },
        Settings {
            bounds: Bounds {
                centres: T::lit(100.0),
                spreads: T::lit(6.0),
                credits: T::lit(2.0),
                boundary_layer: T::lit(0.05),
            },
            deadzone,
            supervisor: Supervisor::SymmetricPositiveDefinite { delta: T::lit(0.02) },
            projection: Projection::Componentwise,
            symmetric: true,
            adapt_spreads: false,
        },
    )
}

/// The experiment's closed loop: [`DURATION`] s at [`DT`] on the paper's plant from its initial state, tracking
/// its reference, with the statistics of the last 5 s.
///
/// # Errors
/// The controller's step errors.
pub fn experiment<T: Real>(controller: &mut RobotController<T>) -> Result<crate::Summary<T, 2>> {
    // Rounded to the nearest step (no `f64::round` without std).
    let steps = (DURATION / DT + 0.5) as u64;
    crate::run(
        controller,
        &nfplants::TwoLinkRobot::<T>::default(),
        &nfplants::TwoLinkRobot::<T>::reference(),
        nfplants::TwoLinkRobot::<T>::initial_state(),
        T::lit(DT),
        steps,
        T::lit(5.0),
        |_| {},
    )
}

#[cfg(feature = "alloc")]
mod initial {
    use super::*;
    use crate::rng::SplitMix64;
    use alloc::vec::Vec;
    use nfcore::init::{CreditFit, Fit, fit_credits};
    use nfplants::{Reference, TwoLinkRobot};

    /// The least-squares credits of §6.2 against the nominal robot at [`FIT_POINTS`] points of (60).
    ///
    /// # Errors
    /// The fit's errors; none for these values.
    pub fn fitted_credits<T: Real>(design: &RobotDesign<T>) -> Result<CreditFit<T, U2, Const<256>>> {
        let nominal = TwoLinkRobot::<T>::nominal();
        let reference = TwoLinkRobot::<T>::reference();
        let mut states = Vec::with_capacity(FIT_POINTS * 4);
        let mut g0 = Vec::with_capacity(FIT_POINTS * 4);
        for k in 0..FIT_POINTS {
            let t = T::lit(PERIOD * k as f64 / FIT_POINTS as f64);
            let x = reference.desired_state::<4>(t);
            let g = nominal.inertia_inverse(&TwoLinkRobot::positions(&x));
            states.extend(x.iter().copied());
            g0.extend([g[(0, 0)], g[(0, 1)], g[(1, 0)], g[(1, 1)]]);
        }
        fit_credits(
            design,
            &states,
            &g0,
            Fit::MinimumNorm {
                tolerance: T::lit(1e-10),
            },
        )
    }

    /// The initial parameters for `seed`: ω fitted, c_u uniform in (−50, 50), θc_i = ω_ii c_u,i, θa = 0.
    ///
    /// # Errors
    /// The fit's errors; none for these values.
    pub fn initial_parameters<T: Real>(design: &RobotDesign<T>, seed: u64) -> Result<RobotParameters<T>> {
        let fit = fitted_credits(design)?;
        let mut rng = SplitMix64::new(seed);
        let mut params = Parameters::from_slices(2, 256, &[T::zero(); 512], &[T::zero(); 512], fit.omega.as_slice())?;
        for i in 0..2 {
            for j in 0..256 {
                let omega = params.omega[(j, i * 2 + i)];
                params.theta_c[(j, i)] = omega * T::lit(rng.uniform(-50.0, 50.0));
            }
        }
        Ok(params)
    }

    /// The controller of §7 for `seed` with deadzone `deadzone`.
    ///
    /// # Errors
    /// None for these values.
    pub fn controller<T: Real>(deadzone: T, seed: u64) -> Result<RobotController<T>> {
        let design = design(deadzone)?;
        let params = initial_parameters(&design, seed)?;
        Controller::new(design, params)
    }
}

#[cfg(feature = "alloc")]
pub use initial::{controller, fitted_credits, initial_parameters};
