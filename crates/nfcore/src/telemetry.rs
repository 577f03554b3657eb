//! An owned, `Copy` record of one step for fixed sizes: what a firmware loop logs, queues or sends while the
//! controller goes on stepping.
//!
//! [`crate::StepReport`] borrows the controller's buffers (free, but the controller stays borrowed until the
//! report is dropped); [`Telemetry`] copies the same quantities into plain arrays, `N` subsystems of order `P`.

use nalgebra::{Const, SMatrix, SVector};

use crate::controller::StepReport;
use crate::real::Real;
use crate::supervisor::Intervention;

/// One step of a fixed-size controller, owned: `N` subsystems of order `P`.
///
/// ```
/// # use nfcore::{Design, GridRuleBase, Membership, Reference, Shape, Telemetry};
/// # use nfcore::nalgebra::{Vector1, Vector2};
/// # let labels: [Membership<f64>; 3] = Membership::evenly_spaced(-1.0, 1.0, Shape::TypeI { b: 1.0 })?;
/// # let rule_base = GridRuleBase::new(&[0, 1], &[&labels, &labels])?;
/// # type Tracker = nfcore::controller_type!(f64, subsystems = 1, order = 2, labels = [3, 3]);
/// # let mut controller: Tracker = Design::builder(rule_base, Vector2::new(4.0, 4.0))
/// #     .q(1.0).gain_centres(20.0).gain_spreads(5.0).gain_credits(0.5)
/// #     .bound_centres(15.0).bound_spreads(6.0).bound_credits(2.0)
/// #     .deadzone(0.001)
/// #     .controller()?;
/// let reference = Reference { trajectory: Vector2::new(0.0, 0.0), feedforward: Vector1::new(0.0) };
/// let mut log = [Telemetry::<f64, 1, 2>::default(); 2];
/// for (k, entry) in log.iter_mut().enumerate() {
///     let x = Vector2::new(0.1 * (k + 1) as f64, 0.0);
///     *entry = controller.step(&x, &reference, 1e-3)?.telemetry(); // the controller is free again
/// }
/// // u = Ĝ⁻¹ (f̂ + r) (32), with e = x − x_d and r = −α · e (24) for this reference.
/// for entry in &log {
///     let u = (entry.f_hat[0] + entry.r[0]) / entry.g_hat[(0, 0)];
///     assert!((entry.u[0] - u).abs() < 1e-12);
///     assert!((entry.r[0] + 4.0 * entry.error[(0, 0)] + 4.0 * entry.error[(1, 0)]).abs() < 1e-12);
/// }
/// assert_eq!(log[0].error[(0, 0)], 0.1);
/// # Ok::<(), nfcore::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Telemetry<T, const N: usize, const P: usize> {
    /// The tracking error: column `i` is `e_i = x_i − (y_id, …, y_id^(p−1))`.
    pub error: SMatrix<T, P, N>,
    /// `f̂_i` (25), (27).
    pub f_hat: SVector<T, N>,
    /// `Ĝ` after the supervisor, the matrix (32) was solved with.
    pub g_hat: SMatrix<T, N, N>,
    /// `r_i = y_id^(p) − α_i · e_i` (24).
    pub r: SVector<T, N>,
    /// The control `u = Ĝ⁻¹ (f̂ + r)` (32).
    pub u: SVector<T, N>,
    /// `σ_i = bᵀ P_i e_i`.
    pub sigma: SVector<T, N>,
    /// `V = ½ Σ e_iᵀ P_i e_i` (45)-(46).
    pub lyapunov: T,
    /// Whether `Σ σ_i² ≤ d_0²`, so adaptation held still (36).
    pub in_deadzone: bool,
    /// Whether the parameters changed in this step.
    pub adapted: bool,
    /// How many parameter components the projection acted on.
    pub projected: usize,
    /// What the nonsingularity supervisor did.
    pub supervisor: Intervention<T>,
}

impl<T: Real, const N: usize, const P: usize> Default for Telemetry<T, N, P> {
    /// All zeros, outside the deadzone, nothing adapted: a placeholder for a log buffer.
    fn default() -> Self {
        Self {
            error: SMatrix::zeros(),
            f_hat: SVector::zeros(),
            g_hat: SMatrix::zeros(),
            r: SVector::zeros(),
            u: SVector::zeros(),
            sigma: SVector::zeros(),
            lyapunov: T::zero(),
            in_deadzone: false,
            adapted: false,
            projected: 0,
            supervisor: Intervention {
                raised: 0,
                coupling_scale: T::one(),
            },
        }
    }
}

impl<T: Real, const N: usize, const P: usize> From<&StepReport<'_, T, Const<N>, Const<P>>> for Telemetry<T, N, P> {
    fn from(report: &StepReport<'_, T, Const<N>, Const<P>>) -> Self {
        Self {
            error: *report.error,
            f_hat: *report.f_hat,
            g_hat: *report.g_hat,
            r: *report.r,
            u: *report.u,
            sigma: *report.sigma,
            lyapunov: report.lyapunov,
            in_deadzone: report.in_deadzone,
            adapted: report.adapted,
            projected: report.projected,
            supervisor: report.supervisor,
        }
    }
}

impl<T: Real, const N: usize, const P: usize> StepReport<'_, T, Const<N>, Const<P>> {
    /// The report as an owned, `Copy` [`Telemetry`], which does not borrow the controller.
    pub fn telemetry(&self) -> Telemetry<T, N, P> {
        Telemetry::from(self)
    }
}
