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

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix2, Vector2};

    use crate::{Design, GridRuleBase, Membership, Parameters, Reference, Shape, Telemetry};

    type Coupled = crate::controller_type!(f64, subsystems = 2, order = 2, labels = [3, 3]);

    /// Two coupled subsystems with nonzero θc, θa and ω, so f̂, Ĝ (off the diagonal too) and the spread term
    /// all take part.
    fn coupled() -> Coupled {
        let labels: [Membership<f64>; 3] = Membership::evenly_spaced(-1.0, 1.0, Shape::TypeIII { b: 2.0 }).unwrap();
        let rule_base = GridRuleBase::new(&[0, 2], &[&labels, &labels]).unwrap();
        let design = Design::builder(rule_base, Matrix2::new(4.0, 9.0, 4.0, 6.0))
            .q(1.0)
            .gain_centres(20.0)
            .gain_spreads(5.0)
            .gain_credits(0.5)
            .bound_centres(15.0)
            .bound_spreads(6.0)
            .bound_credits(2.0)
            .deadzone(0.0)
            .adapt_spreads(true)
            .build()
            .unwrap();
        let value = |k: usize, scale: f64| scale * ((k as f64) * 0.7).sin();
        let theta_c: Vec<f64> = (0..18).map(|k| value(k, 2.0)).collect();
        let theta_a: Vec<f64> = (0..18).map(|k| value(k + 3, 0.5)).collect();
        let omega: Vec<f64> = (0..36).map(|k| value(k + 7, 0.3)).collect();
        let parameters = Parameters::from_slices(2, 9, &theta_c, &theta_a, &omega).unwrap();
        crate::Controller::new(design, parameters).unwrap()
    }

    #[test]
    fn telemetry_is_the_steps_law_recomputed_from_its_parts() {
        let mut controller = coupled();
        let x = Matrix2::new(0.3, -0.2, 0.1, 0.4); // columns x_1, x_2
        let reference = Reference {
            trajectory: Matrix2::new(0.25, 0.0, -0.1, 0.5),
            feedforward: Vector2::new(0.7, -0.3),
        };
        let before = controller.parameters().clone();
        let report = controller.step(&x, &reference, 1e-3).unwrap();
        let telemetry = report.telemetry();
        assert_eq!(
            (*report.u, *report.sigma, report.lyapunov),
            (telemetry.u, telemetry.sigma, telemetry.lyapunov)
        );
        assert_eq!(telemetry.supervisor.raised, 0, "the supervisor must leave this Ĝ alone");
        let design = controller.design();
        // The rule base is shared: a = its strengths at x, s = sqrt(a (1 − a)) for TYPE III, b = 2.
        let a = controller.strengths(0).unwrap().to_vec();
        for i in 0..2 {
            let e = x.column(i) - reference.trajectory.column(i);
            assert_eq!(telemetry.error.column(i), e);
            let r = reference.feedforward[i] - design.alpha().column(i).dot(&e);
            assert!((telemetry.r[i] - r).abs() < 1e-12);
            let f_hat: f64 = (0..9)
                .map(|k| before.theta_c[(k, i)] * a[k] - before.theta_a[(k, i)] * (a[k] * (1.0 - a[k])).sqrt())
                .sum();
            assert!((telemetry.f_hat[i] - f_hat).abs() < 1e-12, "f̂_{i}");
            for j in 0..2 {
                let credits = before.credits(i, j).unwrap();
                let g: f64 = (0..9).map(|k| credits[k] * a[k]).sum::<f64>() + if i == j { 1.0 } else { 0.0 };
                assert!((telemetry.g_hat[(i, j)] - g).abs() < 1e-12, "Ĝ_{i}{j}");
            }
        }
        // u solves (32): Ĝ u = f̂ + r.
        let residual = telemetry.g_hat * telemetry.u - (telemetry.f_hat + telemetry.r);
        assert!(residual.amax() < 1e-12, "{residual}");
        // Owned and Copy: it outlives further steps.
        let copy: Telemetry<f64, 2, 2> = telemetry;
        controller.step(&(x * 2.0), &reference, 1e-3).unwrap();
        assert_eq!(copy, telemetry);
    }
}
