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

use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, DimMin, DimMul, SMatrix, U2, U4};
use nfcore::dims::ControllerAllocator;
use nfcore::{Bounds, Controller, Design, GridRuleBase, Membership, Parameters, Real, Result};

use crate::closed_loop::{Step, Tracker, norms};
use crate::setup::Setup;

/// The robot controller: two subsystems of order 2, 4 inputs with 4 labels each, 256 rules.
pub type RobotController<T> = Controller<T, U2, U2, U4, Const<16>, Const<256>>;
/// Its design.
pub type RobotDesign<T> = Design<T, U2, U2, U4, Const<16>, Const<256>>;
/// Its learned parameters.
pub type RobotParameters<T> = Parameters<T, U2, Const<256>>;

impl<T: Real> Tracker<T, 2, 2> for RobotController<T> {
    fn track(&mut self, state: &SMatrix<T, 2, 2>, target: &nfcore::Reference<T, U2, U2>, dt: T) -> Result<Step<T, 2>> {
        Ok(Step::of(&self.step(state, target, dt)?))
    }

    fn norms(&self) -> [[T; 3]; 2] {
        norms(self.parameters())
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
/// The initial centres c_u are uniform in `(−C_U, C_U)`.
pub const C_U: f64 = 50.0;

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

/// The 256-rule base over (q1, q̇1, q2, q̇2), with fixed (`Const`) or runtime (`Dyn`, with `alloc`) sizes.
///
/// # Errors
/// None for these values.
pub fn rule_base_in<T: Real, K: Dim, L: Dim, M: Dim>() -> Result<GridRuleBase<T, K, L, M>>
where
    DefaultAllocator: Allocator<K> + Allocator<L> + Allocator<M>,
{
    let set = labels()?;
    GridRuleBase::new(&[0, 1, 2, 3], &[&set, &set, &set, &set])
}

/// The rule base with fixed sizes.
///
/// # Errors
/// None for these values.
pub fn rule_base<T: Real>() -> Result<GridRuleBase<T, U4, Const<16>, Const<256>>> {
    rule_base_in()
}

/// The design's numbers of §7 and docs/design.md §5: R_1 = blockdiag(0.005 I, 3000 I, 2000 I),
/// R_2 = blockdiag(0.005 I, 2000 I, 3000 I), so row i of the credit gains is ω_i·'s.
const SETUP: Setup = Setup {
    subsystems: 2,
    alpha: ALPHA,
    q: Q,
    rho: RHO,
    gain_centres: 1.0 / 0.005,
    gain_spreads: 1.0,
    gain_credits: [1.0 / 3000.0, 1.0 / 2000.0],
    bounds: Bounds {
        centres: 100.0,
        spreads: 6.0,
        credits: 2.0,
        boundary_layer: 0.05,
    },
    delta: 0.02,
    symmetric: true,
    adapt_spreads: false,
};

/// The symmetric design with deadzone `deadzone`, with fixed or runtime sizes.
///
/// # Errors
/// [`nfcore::Error::Dimension`] for fixed sizes other than the robot's; none otherwise.
pub fn design_in<T, N, P, K, L, M>(deadzone: T) -> Result<Design<T, N, P, K, L, M>>
where
    T: Real,
    N: DimMul<N>,
    P: DimMin<P, Output = P>,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    SETUP.design(deadzone, rule_base_in)
}

/// The symmetric design with the robot's fixed sizes.
///
/// # Errors
/// None for these values.
pub fn design<T: Real>(deadzone: T) -> Result<RobotDesign<T>> {
    design_in(deadzone)
}

/// The experiment's closed loop: [`DURATION`] s at [`DT`] on the paper's plant from its initial state, tracking
/// its reference, with the statistics of the last 5 s.
///
/// # Errors
/// The controller's step errors.
pub fn experiment<T: Real>(controller: &mut RobotController<T>) -> Result<crate::Summary<T, 2>> {
    crate::run(
        controller,
        &nfplants::TwoLinkRobot::<T>::default(),
        &nfplants::TwoLinkRobot::<T>::reference(),
        nfplants::TwoLinkRobot::<T>::initial_state(),
        T::lit(DT),
        crate::steps(DURATION, DT),
        T::lit(crate::WINDOW),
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
    pub fn fitted_credits<T, N, P, K, L, M>(design: &Design<T, N, P, K, L, M>) -> Result<CreditFit<T, N, M>>
    where
        T: Real,
        N: DimMul<N>,
        P: Dim,
        K: Dim,
        L: Dim,
        M: Dim,
        DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
    {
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
    pub fn initial_parameters_in<T, N, P, K, L, M>(
        design: &Design<T, N, P, K, L, M>,
        seed: u64,
    ) -> Result<Parameters<T, N, M>>
    where
        T: Real,
        N: DimMul<N>,
        P: Dim,
        K: Dim,
        L: Dim,
        M: Dim,
        DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
    {
        let fit = fitted_credits(design)?;
        let (n, m) = (design.subsystems(), design.rules());
        let zeros = alloc::vec![T::zero(); n * m];
        let mut params = Parameters::from_slices(n, m, &zeros, &zeros, fit.omega.as_slice())?;
        let mut rng = SplitMix64::new(seed);
        for i in 0..n {
            for j in 0..m {
                let omega = params.omega[(j, i * n + i)];
                params.theta_c[(j, i)] = omega * T::lit(rng.uniform(-C_U, C_U));
            }
        }
        Ok(params)
    }

    /// The initial parameters with the robot's fixed sizes.
    ///
    /// # Errors
    /// The fit's errors; none for these values.
    pub fn initial_parameters<T: Real>(design: &RobotDesign<T>, seed: u64) -> Result<RobotParameters<T>> {
        initial_parameters_in(design, seed)
    }

    /// The controller of §7 for `seed` with deadzone `deadzone`, with fixed or runtime sizes.
    ///
    /// # Errors
    /// [`nfcore::Error::Dimension`] for fixed sizes other than the robot's; none otherwise.
    pub fn controller_in<T, N, P, K, L, M>(deadzone: T, seed: u64) -> Result<Controller<T, N, P, K, L, M>>
    where
        T: Real,
        N: DimMul<N>,
        P: DimMin<P, Output = P>,
        K: Dim,
        L: Dim,
        M: Dim,
        DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
    {
        let design = design_in(deadzone)?;
        let params = initial_parameters_in(&design, seed)?;
        Controller::new(design, params)
    }

    /// The controller of §7 for `seed` with deadzone `deadzone`.
    ///
    /// # Errors
    /// None for these values.
    pub fn controller<T: Real>(deadzone: T, seed: u64) -> Result<RobotController<T>> {
        controller_in(deadzone, seed)
    }
}

#[cfg(feature = "alloc")]
pub use initial::{controller, controller_in, fitted_credits, initial_parameters, initial_parameters_in};
