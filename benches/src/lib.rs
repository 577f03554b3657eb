//! # nfbench
//!
//! What the criterion benches share: states and references taken along the reference trajectories of §7 (so the
//! measured work is the work of a real run, with realistic firing patterns and supervisor activity), split into
//! the steps that adapt and the steps inside the deadzone, and the runtime-size (`Dyn`) copy of a fixed-size
//! controller, built from the same values.

use nalgebra::{DMatrix, DVector, DefaultAllocator, Dim, DimMul, Dyn, OMatrix, OVector};
use nfcore::dims::ControllerAllocator;
use nfcore::{Controller, Design, Error, Gains, GridRuleBase, Membership, Parameters, Real, Reference, Result};
use nfpaper::{pendulum, robot, run};
use nfplants::{InvertedPendulum, Reference as Trajectory, TwoLinkRobot};

/// A controller with every size chosen at run time.
pub type DynController<T> = Controller<T, Dyn, Dyn, Dyn, Dyn, Dyn>;

/// A measured state `x` with its reference, ready for [`Controller::step`].
pub type Point<T, P, N> = (OMatrix<T, P, N>, Reference<T, P, N>);

/// Points split by where they fall: `(adapting, in_deadzone)`.
pub type Split<T, P, N> = (Vec<Point<T, P, N>>, Vec<Point<T, P, N>>);

/// One recorded control instant in `f64`, column-major: the measured state `x` (`p × n`), the reference
/// trajectory (`p × n`) and the feedforward (`n`).
#[derive(Clone, Debug, PartialEq)]
pub struct Instant {
    /// Relative degree `p`.
    pub order: usize,
    /// Subsystems `n`.
    pub subsystems: usize,
    /// Column `i` is `x_i`.
    pub state: Vec<f64>,
    /// Column `i` is `(y_id, …, y_id^(p−1))`.
    pub trajectory: Vec<f64>,
    /// `y_id^(p)`.
    pub feedforward: Vec<f64>,
}

impl Instant {
    /// The state and reference in the scalar `T` and the dimensions `P`, `N` (fixed or runtime).
    pub fn typed<T, P, N>(&self) -> (OMatrix<T, P, N>, Reference<T, P, N>)
    where
        T: Real,
        P: Dim,
        N: Dim,
        DefaultAllocator: nalgebra::allocator::Allocator<P, N> + nalgebra::allocator::Allocator<N>,
    {
        let (p, n) = (P::from_usize(self.order), N::from_usize(self.subsystems));
        let cast = |v: &[f64]| v.iter().map(|&x| T::lit(x)).collect::<Vec<T>>();
        (
            OMatrix::from_column_slice_generic(p, n, &cast(&self.state)),
            Reference {
                trajectory: OMatrix::from_column_slice_generic(p, n, &cast(&self.trajectory)),
                feedforward: OVector::from_column_slice_generic(n, nalgebra::U1, &cast(&self.feedforward)),
            },
        )
    }
}

/// Records every `stride`-th control instant of a 20 s closed loop, as the paper runs it.
#[allow(clippy::too_many_arguments)]
fn record<C, Pl, R, const N: usize, const U: usize, const P: usize>(
    controller: &mut C,
    plant: &Pl,
    reference: &R,
    x0: nalgebra::SVector<f64, N>,
    dt: f64,
    duration: f64,
    stride: usize,
) -> Result<Vec<Instant>>
where
    C: nfpaper::Tracker<f64, P, U>,
    Pl: nfplants::Plant<f64, N, U>,
    R: Trajectory<f64, U>,
{
    let steps = (duration / dt).round() as u64;
    let mut out = Vec::new();
    let mut k = 0usize;
    run(controller, plant, reference, x0, dt, steps, 0.0, |sample| {
        if k.is_multiple_of(stride.max(1)) {
            let mut trajectory = vec![0.0; P * U];
            for order in 0..P {
                for (i, &v) in reference.derivative(order, sample.t).iter().enumerate() {
                    trajectory[i * P + order] = v;
                }
            }
            out.push(Instant {
                order: P,
                subsystems: U,
                state: sample.x.iter().copied().collect(),
                trajectory,
                feedforward: reference.derivative(P, sample.t).iter().copied().collect(),
            });
        }
        k += 1;
    })?;
    Ok(out)
}

/// Every `stride`-th instant of the pendulum's 20 s run of §7 (seed `seed`, f64).
///
/// # Errors
/// The closed loop's errors; none for the paper's setting.
pub fn pendulum_instants(seed: u64, stride: usize) -> Result<Vec<Instant>> {
    let mut controller = pendulum::controller::<f64>(seed)?;
    record(
        &mut controller,
        &InvertedPendulum::default(),
        &InvertedPendulum::reference(),
        InvertedPendulum::initial_state(),
        pendulum::DT,
        pendulum::DURATION,
        stride,
    )
}

/// Every `stride`-th instant of the robot's 20 s run of §7 (deadzone `deadzone`, seed `seed`, f64).
///
/// # Errors
/// The closed loop's errors; none for the paper's setting.
pub fn robot_instants(deadzone: f64, seed: u64, stride: usize) -> Result<Vec<Instant>> {
    let mut controller = robot::controller::<f64>(deadzone, seed)?;
    record(
        &mut controller,
        &TwoLinkRobot::default(),
        &TwoLinkRobot::reference(),
        TwoLinkRobot::initial_state(),
        robot::DT,
        robot::DURATION,
        stride,
    )
}

/// Typed instants, split by where they fall: `(adapting, in_deadzone)`.
///
/// The deadzone test `Σ σ_i² ≤ d_0²` depends only on the error `x − x_d`, not on the parameters, so the split
/// made once with a copy of `controller` holds for every later parameter value.
pub fn split<T, N, P, K, L, M>(
    controller: &Controller<T, N, P, K, L, M>,
    instants: &[Instant],
) -> Result<Split<T, P, N>>
where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    let mut probe = controller.clone();
    probe.freeze(true);
    let (mut adapting, mut deadzone) = (Vec::new(), Vec::new());
    for instant in instants {
        let (x, reference) = instant.typed::<T, P, N>();
        let inside = probe.step(&x, &reference, T::lit(1e-3))?.in_deadzone;
        if inside {
            deadzone.push((x, reference));
        } else {
            adapting.push((x, reference));
        }
    }
    Ok((adapting, deadzone))
}

/// The same controller (design and parameters, value for value) with every size chosen at run time.
///
/// # Errors
/// The design's validation errors; none for a valid fixed-size controller.
pub fn to_dyn<T, N, P, K, L, M>(controller: &Controller<T, N, P, K, L, M>) -> Result<DynController<T>>
where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    to_dyn_with(controller, controller.design().settings())
}

/// As [`to_dyn`] with other scalar settings (projection, symmetric variant, …), for variants of the paper's
/// setting.
///
/// # Errors
/// The design's validation errors.
pub fn to_dyn_with<T, N, P, K, L, M>(
    controller: &Controller<T, N, P, K, L, M>,
    settings: nfcore::Settings<T>,
) -> Result<DynController<T>>
where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    let d = controller.design();
    let (n, p, m) = (d.subsystems(), d.order(), d.rules());
    let mut bases = Vec::with_capacity(n);
    for i in 0..n {
        let rb = d
            .rule_base(i)
            .ok_or(Error::Inconsistent("a subsystem without a rule base"))?;
        let inputs: Vec<usize> = (0..rb.inputs()).filter_map(|k| rb.input_index(k)).collect();
        let labels: Vec<&[Membership<T>]> = (0..rb.inputs()).filter_map(|k| rb.labels(k)).collect();
        bases.push(GridRuleBase::<T, Dyn, Dyn, Dyn>::new(&inputs, &labels)?);
    }
    let riccati: Vec<DMatrix<T>> = (0..n)
        .filter_map(|i| d.riccati(i))
        .map(|pm| DMatrix::from_column_slice(p, p, pm.as_slice()))
        .collect();
    let g = d.gains();
    let design = Design::<T, Dyn, Dyn, Dyn, Dyn, Dyn>::new(
        DVector::from_vec(bases),
        d.shape(),
        DMatrix::from_column_slice(p, n, d.alpha().as_slice()),
        DVector::from_vec(riccati),
        Gains {
            centres: DVector::from_column_slice(g.centres.as_slice()),
            spreads: DVector::from_column_slice(g.spreads.as_slice()),
            credits: DMatrix::from_column_slice(n, n, g.credits.as_slice()),
        },
        settings,
    )?;
    let theta = controller.parameters();
    let parameters = Parameters::<T, Dyn, Dyn>::from_slices(
        n,
        m,
        theta.theta_c.as_slice(),
        theta.theta_a.as_slice(),
        theta.omega.as_slice(),
    )?;
    DynController::new(design, parameters)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dyn_copy_steps_like_the_fixed_size_controller() {
        let instants = pendulum_instants(0, 2000).unwrap();
        let mut fixed = pendulum::controller::<f64>(0).unwrap();
        let mut runtime = to_dyn(&fixed).unwrap();
        for instant in &instants {
            let (x, r) = instant.typed::<f64, nalgebra::U2, nalgebra::U1>();
            let (xd, rd) = instant.typed::<f64, Dyn, Dyn>();
            let a = fixed.step(&x, &r, 1e-3).unwrap().u[0];
            let b = runtime.step(&xd, &rd, 1e-3).unwrap().u[0];
            // Same values, same operations in the same order: the same bits.
            assert_eq!(a.to_bits(), b.to_bits());
        }
    }

    #[test]
    fn robot_trajectory_has_both_kinds_of_step() {
        let instants = robot_instants(robot::DEADZONES[0], 0, 400).unwrap();
        assert_eq!(instants.len(), 50);
        let controller = robot::controller::<f64>(robot::DEADZONES[0], 0).unwrap();
        let (adapting, deadzone) = split(&controller, &instants).unwrap();
        assert_eq!(adapting.len() + deadzone.len(), 50);
        // With d_0 = 0.01 the run spends about half its steps on each side (509 and 491 of 1000 at stride 20).
        assert!(
            adapting.len() >= 10 && deadzone.len() >= 10,
            "{} {}",
            adapting.len(),
            deadzone.len()
        );
    }
}
