//! The inverted pendulum experiment of §7 (Fig. 10), with the values of docs/design.md §5 where the paper's are
//! missing or infeasible.
//!
//! | setting | value | source |
//! |---|---|---|
//! | rule base | 5 TYPE III (b = 2) labels per state, centres {−π/6, −π/12, 0, π/12, π/6}, spread π/12: 25 rules | Fig. 9 lost; docs/design.md §5 |
//! | α | (10, 100) | §7 |
//! | Q, ρ | 10 I, 0.5 | §7 gives ρ = 0.02, infeasible (γ* = 0.316) |
//! | R | blockdiag(0.02 I, 0.01 I, 1.0 I): gains 50, 100, 1 | §7 |
//! | M, ε* | abs(θc) ≤ 15, abs(θa) ≤ 6, abs(ω) ≤ 2; 0.05 | §7 |
//! | initial | c_u uniform in [−12, 12], a_L = a_R = 2 (a_LR = 0), ω = 1, θc = ω c_u | §7 |
//! | d_0, δ | 0.005, 0.1 | docs/design.md §5 |

use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, DimMin, DimMul, SMatrix, U1, U2};
use nfcore::dims::ControllerAllocator;
use nfcore::{Bounds, Controller, Design, GridRuleBase, Membership, Parameters, Real, Result, Shape};

use crate::closed_loop::{Step, Tracker, norms};
use crate::rng::SplitMix64;
use crate::setup::Setup;

/// The pendulum controller: one subsystem of order 2, 2 inputs with 5 labels each, 25 rules.
pub type PendulumController<T> = Controller<T, U1, U2, U2, Const<10>, Const<25>>;
/// Its design.
pub type PendulumDesign<T> = Design<T, U1, U2, U2, Const<10>, Const<25>>;
/// Its learned parameters.
pub type PendulumParameters<T> = Parameters<T, U1, Const<25>>;

impl<T: Real> Tracker<T, 2, 1> for PendulumController<T> {
    fn track(&mut self, state: &SMatrix<T, 2, 1>, target: &nfcore::Reference<T, U2, U1>, dt: T) -> Result<Step<T, 1>> {
        Ok(Step::of(&self.step(state, target, dt)?))
    }

    fn norms(&self) -> [[T; 3]; 1] {
        norms(self.parameters())
    }
}

/// α of (24): `α_1 = 10` on the position error, `α_2 = 100` on the velocity error.
pub const ALPHA: [f64; 2] = [10.0, 100.0];
/// Q = 10 I of (35).
pub const Q: f64 = 10.0;
/// The attenuation level ρ: the paper's 0.02 is below γ* = 0.316.
pub const RHO: f64 = 0.5;
/// The deadzone d_0.
pub const DEADZONE: f64 = 0.005;
/// The control period, s.
pub const DT: f64 = 1e-3;
/// The run length, s.
pub const DURATION: f64 = 20.0;
/// The initial centres c_u are uniform in `[−C_U, C_U]`.
pub const C_U: f64 = 12.0;

/// The 25-rule base over (θ, θ̇), with fixed (`Const`) or runtime (`Dyn`, with `alloc`) sizes.
///
/// # Errors
/// None for these values; the constructors' errors are passed on.
pub fn rule_base_in<T: Real, K: Dim, L: Dim, M: Dim>() -> Result<GridRuleBase<T, K, L, M>>
where
    DefaultAllocator: Allocator<K> + Allocator<L> + Allocator<M>,
{
    let pi = core::f64::consts::PI;
    let spread = T::lit(pi / 12.0);
    let mut labels = [Membership::Gaussian {
        centre: T::zero(),
        width: T::one(),
    }; 5];
    for (label, k) in labels.iter_mut().zip([-2.0, -1.0, 0.0, 1.0, 2.0]) {
        *label = Membership::lr(T::lit(k * pi / 12.0), spread, spread, Shape::TypeIII { b: T::lit(2.0) })?;
    }
    GridRuleBase::new(&[0, 1], &[&labels, &labels])
}

/// The rule base with fixed sizes.
///
/// # Errors
/// None for these values.
pub fn rule_base<T: Real>() -> Result<GridRuleBase<T, U2, Const<10>, Const<25>>> {
    rule_base_in()
}

/// The design's numbers of §7 and docs/design.md §5.
const SETUP: Setup = Setup {
    subsystems: 1,
    alpha: ALPHA,
    q: Q,
    rho: RHO,
    gain_centres: 1.0 / 0.02,
    gain_spreads: 1.0 / 0.01,
    gain_credits: [1.0, 1.0],
    bounds: Bounds {
        centres: 15.0,
        spreads: 6.0,
        credits: 2.0,
        boundary_layer: 0.05,
    },
    delta: 0.1,
    symmetric: false,
    adapt_spreads: true,
};

/// The design with deadzone `deadzone` (the paper's setting is [`DEADZONE`]), with fixed or runtime sizes.
///
/// # Errors
/// [`nfcore::Error::Dimension`] for fixed sizes other than the pendulum's; none otherwise.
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

/// The design with the pendulum's fixed sizes.
///
/// # Errors
/// None for these values.
pub fn design<T: Real>(deadzone: T) -> Result<PendulumDesign<T>> {
    design_in(deadzone)
}

/// The initial parameters for `seed`: c_u uniform in [−12, 12], ω = 1, θc = ω c_u, θa = a_LR = 0.
///
/// # Errors
/// [`nfcore::Error::Dimension`] for fixed sizes other than the pendulum's; none otherwise.
pub fn initial_parameters_in<T, N, M>(seed: u64) -> Result<Parameters<T, N, M>>
where
    T: Real,
    N: DimMul<N>,
    M: Dim,
    DefaultAllocator: Allocator<M, N> + Allocator<M, nalgebra::DimProd<N, N>>,
{
    let mut rng = SplitMix64::new(seed);
    let omega = [T::one(); 25];
    let mut theta_c = [T::zero(); 25];
    for (c, w) in theta_c.iter_mut().zip(omega.iter()) {
        *c = *w * T::lit(rng.uniform(-C_U, C_U));
    }
    Parameters::from_slices(1, 25, &theta_c, &[T::zero(); 25], &omega)
}

/// The initial parameters with the pendulum's fixed sizes.
///
/// # Errors
/// None for these values.
pub fn initial_parameters<T: Real>(seed: u64) -> Result<PendulumParameters<T>> {
    initial_parameters_in(seed)
}

/// The controller of §7 for `seed` with deadzone `deadzone`, with fixed or runtime sizes.
///
/// # Errors
/// [`nfcore::Error::Dimension`] for fixed sizes other than the pendulum's; none otherwise.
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
    Controller::new(design_in(deadzone)?, initial_parameters_in(seed)?)
}

/// The controller of §7 for `seed`, with the paper's deadzone.
///
/// # Errors
/// None for these values.
pub fn controller<T: Real>(seed: u64) -> Result<PendulumController<T>> {
    controller_in(T::lit(DEADZONE), seed)
}

/// The experiment's closed loop: [`DURATION`] s at [`DT`] on the paper's plant from its initial state, tracking
/// its reference, with the statistics of the last 5 s.
///
/// # Errors
/// The controller's step errors.
pub fn experiment<T: Real>(controller: &mut PendulumController<T>) -> Result<crate::Summary<T, 1>> {
    crate::run(
        controller,
        &nfplants::InvertedPendulum::<T>::default(),
        &nfplants::InvertedPendulum::<T>::reference(),
        nfplants::InvertedPendulum::<T>::initial_state(),
        T::lit(DT),
        crate::steps(DURATION, DT),
        T::lit(crate::WINDOW),
        |_| {},
    )
}
