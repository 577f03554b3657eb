//! The adaptive decoupling controller of §4-§5: inference, supervision, the control law (32) and the deadzone
//! adaptation (34)-(39), in one allocation-free, panic-free step.
//!
//! ```text
//! e_i     = x_i − (y_id, …, y_id^(p−1))
//! a_i     = firing strengths of the x-rule base                 layer 2
//! f̂_i     = θc_i · a_i − θa_i · s_i,   s_i = a_i L⁻¹(a_i)       layer 3 (25), (27)
//! Ĝ_ij    = ω_ij · a_i + δ_ij                                    (27), (30)
//! r_i     = y_id^(p) − α_i · e_i                                 (24)
//! u       = Ĝ⁻¹ (f̂ + r)    after the supervisor                  layer 4 (32)
//! σ_i     = bᵀ P_i e_i,    V = ½ Σ e_iᵀ P_i e_i
//! ```

use nalgebra::{DefaultAllocator, Dim, DimMul, DimProd, OMatrix, OVector};

use crate::adaptation::{self, Inside, Signals};
use crate::aligned::Aligned;
use crate::design::Design;
use crate::dims::ControllerAllocator;
use crate::error::{Error, Result, all_finite, finite, positive, same_size};
use crate::estimate::{f_hat_from, g_hat_entry, g_hat_from, layer_column, layer_dots, strength_column};
use crate::fsrca::lmom_location;
use crate::linalg::{dot, solve_in_place};
use crate::parameters::Parameters;
use crate::real::Real;
use crate::step_options::{Hold, Saturation, StepOptions, check_limits, limit};
use crate::supervisor::Intervention;

/// The reference of one step: `y_d` and its derivatives up to order `p`, per subsystem.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference<T, P, N>
where
    T: Real,
    P: Dim,
    N: Dim,
    DefaultAllocator: nalgebra::allocator::Allocator<P, N> + nalgebra::allocator::Allocator<N>,
{
    /// Column `i` is `(y_id, ẏ_id, …, y_id^(p−1))`, compared with `x_i`.
    pub trajectory: OMatrix<T, P, N>,
    /// Entry `i` is `y_id^(p)`, the feedforward of (24).
    pub feedforward: OVector<T, N>,
}

/// What one step did, for telemetry and plots (borrowing the controller's buffers, so it costs nothing; with
/// fixed sizes [`StepReport::telemetry`] copies it into an owned [`crate::Telemetry`]).
#[derive(Debug)]
pub struct StepReport<'a, T, N, P>
where
    T: Real,
    N: Dim,
    P: Dim,
    DefaultAllocator:
        nalgebra::allocator::Allocator<N> + nalgebra::allocator::Allocator<N, N> + nalgebra::allocator::Allocator<P, N>,
{
    /// The control `u` of (32), to apply until the next step.
    pub u: &'a OVector<T, N>,
    /// `σ_i = bᵀ P_i e_i`, the adaptation error of each subsystem.
    pub sigma: &'a OVector<T, N>,
    /// Whether `Σ σ_i² ≤ d_0²`, so adaptation held still (36).
    pub in_deadzone: bool,
    /// Whether the parameters changed in this step (outside the deadzone and not frozen).
    pub adapted: bool,
    /// How many parameter components the projection acted on.
    pub projected: usize,
    /// What the nonsingularity supervisor did.
    pub supervisor: Intervention<T>,
    /// `V = ½ Σ e_iᵀ P_i e_i`, the error part of the Lyapunov function (45)-(46).
    pub lyapunov: T,
    /// How many inputs were at their limit (see [`StepOptions::input_limits`]); 0 without limits.
    pub saturated: usize,
    /// Whether the step had a measurement; `false` for a held control ([`Controller::missing_step`]), whose
    /// `sigma` and `lyapunov` are those of the last measured step and `error`, `f_hat`, `g_hat`, `r` those of the
    /// last computation.
    pub measured: bool,
    /// The tracking error: column `i` is `e_i = x_i − (y_id, …, y_id^(p−1))`.
    pub error: &'a OMatrix<T, P, N>,
    /// `f̂_i`, the estimate of `f_i` (25), (27).
    pub f_hat: &'a OVector<T, N>,
    /// `Ĝ` after the supervisor, the matrix (32) was solved with.
    pub g_hat: &'a OMatrix<T, N, N>,
    /// `r_i = y_id^(p) − α_i · e_i` (24).
    pub r: &'a OVector<T, N>,
}

/// Running totals since construction or the last [`Controller::reset_counters`]; each saturates at `u64::MAX`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Steps taken.
    pub steps: u64,
    /// Steps in which the parameters changed.
    pub adaptations: u64,
    /// Steps inside the deadzone.
    pub deadzone: u64,
    /// Steps in which the supervisor changed Ĝ.
    pub supervisor_interventions: u64,
    /// Parameter components the projection acted on, summed over steps.
    pub projections: u64,
    /// Steps with at least one input at its limit ([`StepOptions::input_limits`]).
    pub saturated: u64,
    /// Steps without a measurement, whose control was held ([`Controller::missing_step`]).
    pub missing: u64,
}

/// The adaptive neuro-fuzzy controller: a [`Design`] and the [`Parameters`] it learns, with preallocated buffers.
#[derive(Clone, Debug)]
pub struct Controller<T, N, P, K, L, M>
where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    design: Design<T, N, P, K, L, M>,
    parameters: Aligned<Parameters<T, N, M>>,
    /// A bound on each column of the parameters, for the once-per-column box test, updated with them.
    inside: Inside<T, N>,
    frozen: bool,
    counters: Counters,
    /// θa or its adaptation is nonzero: the spread regressor s_i must be computed.
    spreads_active: bool,
    // What a caller can read between steps (the last step's outcome), changed only when a step succeeds: the
    // firing strengths are double-buffered (a step writes `strengths[!live]` and flips `live` on success), the
    // control, σ and V are copied from the working buffers.
    /// Layer 2: column i holds a_i (only column 0 when the rule base is shared); `strengths[live]` is the last
    /// step's, the other one the working buffer.
    strengths: [Aligned<OMatrix<T, M, N>>; 2],
    live: bool,
    u: OVector<T, N>,
    sigma: OVector<T, N>,
    lyapunov: T,
    // Working buffers of one step.
    /// The spread regressors s_i, laid out like `strengths`.
    spread_regressors: Aligned<OMatrix<T, M, N>>,
    error: OMatrix<T, P, N>,
    /// `P_i e_i` of one subsystem.
    pe: OVector<T, P>,
    g_hat: OMatrix<T, N, N>,
    scratch: OMatrix<T, N, N>,
    vectors: OMatrix<T, N, N>,
    rhs: OVector<T, N>,
    next_u: OVector<T, N>,
    next_sigma: OVector<T, N>,
    /// σ as the update sees it: 0 for a paused subsystem.
    adapt_sigma: OVector<T, N>,
    /// 1 for an input at its limit, else 0.
    saturated: OVector<T, N>,
    radial: OVector<T, N>,
    /// For the step's report: f̂, r and Ĝ after the supervisor (`g_hat` is factorised in place by the solve).
    f_hat: OVector<T, N>,
    r: OVector<T, N>,
    g_supervised: OMatrix<T, N, N>,
}

impl<T, N, P, K, L, M> Controller<T, N, P, K, L, M>
where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    /// A controller starting from `parameters`.
    ///
    /// # Errors
    /// As [`Self::set_parameters`].
    pub fn new(design: Design<T, N, P, K, L, M>, parameters: Parameters<T, N, M>) -> Result<Self> {
        Self::with_parameters(design, |theta| {
            *theta = parameters;
            Ok(())
        })
    }

    /// A controller whose parameters `fill` writes in place, from zero, and are then checked as
    /// [`Self::set_parameters`] checks them: no copy of the parameters or of the controller is made on the way,
    /// which on a microcontroller is stack (the robot's parameters are 8 KB in `f32`).
    #[inline(always)] // Built in the caller's frame: a frame of its own held a second controller (14 KB for the robot).
    pub(crate) fn with_parameters(
        design: Design<T, N, P, K, L, M>,
        fill: impl FnOnce(&mut Parameters<T, N, M>) -> Result<()>,
    ) -> Result<Self> {
        let n = N::from_usize(design.subsystems());
        let p = P::from_usize(design.order());
        let m = M::from_usize(design.rules());
        let mut controller = Self {
            // Both set once the parameters are written.
            inside: Inside::none(n),
            parameters: Aligned(Parameters::zeros(n, m)),
            frozen: false,
            counters: Counters::default(),
            spreads_active: design.adapt_spreads,
            strengths: [
                Aligned(OMatrix::zeros_generic(m, n)),
                Aligned(OMatrix::zeros_generic(m, n)),
            ],
            live: false,
            lyapunov: T::zero(),
            next_u: OVector::zeros_generic(n, nalgebra::U1),
            next_sigma: OVector::zeros_generic(n, nalgebra::U1),
            adapt_sigma: OVector::zeros_generic(n, nalgebra::U1),
            saturated: OVector::zeros_generic(n, nalgebra::U1),
            spread_regressors: Aligned(OMatrix::zeros_generic(m, n)),
            error: OMatrix::zeros_generic(p, n),
            pe: OVector::zeros_generic(p, nalgebra::U1),
            g_hat: OMatrix::zeros_generic(n, n),
            scratch: OMatrix::zeros_generic(n, n),
            vectors: OMatrix::zeros_generic(n, n),
            rhs: OVector::zeros_generic(n, nalgebra::U1),
            u: OVector::zeros_generic(n, nalgebra::U1),
            sigma: OVector::zeros_generic(n, nalgebra::U1),
            radial: OVector::zeros_generic(n, nalgebra::U1),
            f_hat: OVector::zeros_generic(n, nalgebra::U1),
            r: OVector::zeros_generic(n, nalgebra::U1),
            g_supervised: OMatrix::zeros_generic(n, n),
            design,
        };
        fill(&mut controller.parameters)?;
        check_parameters(&controller.design, &controller.parameters)?;
        controller.spreads_active =
            spreads_active(controller.design.adapt_spreads, controller.parameters.theta_a.iter());
        controller.inside = Inside::of(&controller.parameters);
        Ok(controller)
    }

    /// The design.
    pub fn design(&self) -> &Design<T, N, P, K, L, M> {
        &self.design
    }

    /// The learned parameters.
    pub fn parameters(&self) -> &Parameters<T, N, M> {
        &self.parameters
    }

    /// Replaces the learned parameters whole (a checkpoint restore).
    ///
    /// # Errors
    /// [`Error::Dimension`] for a size other than the design's, [`Error::NonFinite`] for NaN or infinity,
    /// [`Error::OutOfRange`] for a component outside M widened by ε*, [`Error::Inconsistent`] for credits that
    /// are not symmetric in the symmetric variant. On error nothing changes.
    pub fn set_parameters(&mut self, parameters: Parameters<T, N, M>) -> Result<()> {
        check_parameters(&self.design, &parameters)?;
        self.spreads_active = spreads_active(self.design.adapt_spreads, parameters.theta_a.iter());
        self.inside = Inside::of(&parameters);
        *self.parameters = parameters;
        Ok(())
    }

    /// Stops (`true`) or resumes (`false`) adaptation; the control law keeps running.
    pub fn freeze(&mut self, frozen: bool) {
        self.frozen = frozen;
    }

    /// Whether adaptation is frozen.
    pub fn frozen(&self) -> bool {
        self.frozen
    }

    /// Running totals.
    pub fn counters(&self) -> Counters {
        self.counters
    }

    /// Restores running totals (with the parameters, a checkpoint restore).
    pub fn set_counters(&mut self, counters: Counters) {
        self.counters = counters;
    }

    /// Zeroes the running totals.
    pub fn reset_counters(&mut self) {
        self.counters = Counters::default();
    }

    /// The last control `u`.
    pub fn control(&self) -> &OVector<T, N> {
        &self.u
    }

    /// The adaptation errors σ of the last measured step (zeros before the first).
    pub fn sigma(&self) -> &OVector<T, N> {
        &self.sigma
    }

    /// `V = ½ Σ e_iᵀ P_i e_i` of the last measured step (0 before the first).
    pub fn lyapunov(&self) -> T {
        self.lyapunov
    }

    /// Restores what the last step left for a later one to read (with the parameters, the counters and the
    /// firing strengths, a checkpoint restore): the control `u` that a held step ([`Hold::Last`]) returns, and
    /// the σ and V that a held step reports ([`Self::control`], [`Self::sigma`], [`Self::lyapunov`]). The
    /// `error`, `f_hat`, `g_hat` and `r` of a later held report stay those of this controller's last computation.
    ///
    /// # Errors
    /// [`Error::Dimension`] for `u` or `sigma` not `n` long, [`Error::NonFinite`] for NaN or infinity,
    /// [`Error::OutOfRange`] for `lyapunov < 0`. On error nothing changes.
    pub fn restore_observables(&mut self, u: &[T], sigma: &[T], lyapunov: T) -> Result<()> {
        let n = self.design.subsystems();
        same_size("u (subsystems n)", n, u.len())?;
        same_size("sigma (subsystems n)", n, sigma.len())?;
        all_finite("u", u)?;
        all_finite("sigma", sigma)?;
        finite("lyapunov", lyapunov)?;
        if lyapunov < T::zero() {
            return Err(Error::OutOfRange {
                name: "lyapunov",
                value: lyapunov.to_f64(),
                min: 0.0,
                max: f64::INFINITY,
            });
        }
        self.u.as_mut_slice().copy_from_slice(u);
        self.sigma.as_mut_slice().copy_from_slice(sigma);
        self.lyapunov = lyapunov;
        Ok(())
    }

    /// The firing strengths `a_i` of the last step (layer 2 of §4.2).
    pub fn strengths(&self, i: usize) -> Option<&[T]> {
        let column = strength_column(self.design.shared, i);
        if i >= self.design.subsystems() {
            return None;
        }
        let m = self.design.rules();
        self.live_strengths().as_slice().get(column * m..(column + 1) * m)
    }

    /// The implication locations `c̃_i^j` of the last step (layer 3 of §4.2), written to `out` (length m):
    ///
    /// ```text
    /// c̃^j = c_u^j − β^j a_LR^j L⁻¹(A^j),   β^j = 1/ω_ii^j,  c_u^j = θc^j / ω_ii^j        (23)
    /// ```
    ///
    /// A rule with ω_ii^j = 0 has no location; it is written as 0.
    ///
    /// # Errors
    /// [`Error::Dimension`] if `i ≥ n` or `out` is not `m` long; [`Error::Overflow`] when a location lies beyond
    /// the scalar's range (a credit ω_ii^j near 0), with `out` then written up to that rule.
    pub fn implication_locations(&self, i: usize, out: &mut [T]) -> Result<()> {
        let n = self.design.subsystems();
        if i >= n {
            return Err(Error::Dimension {
                name: "subsystem index",
                expected: n,
                found: i,
            });
        }
        same_size("implication locations", self.design.rules(), out.len())?;
        let strengths = self.strengths(i).unwrap_or(&[]);
        let credits = self.parameters.credits(i, i).unwrap_or(&[]);
        let centres = self.parameters.theta_c.column(i);
        let spreads = self.parameters.theta_a.column(i);
        for ((((c, &a), &w), &tc), &ta) in out
            .iter_mut()
            .zip(strengths)
            .zip(credits)
            .zip(centres.iter())
            .zip(spreads.iter())
        {
            // (23) with c_u = θc/ω_ii and β a_LR = θa/ω_ii.
            *c = if w == T::zero() {
                T::zero()
            } else {
                lmom_location(tc / w, ta / w, self.design.shape, a)
            };
            if !c.is_finite() {
                return Err(Error::Overflow("implication location (23), theta_c / omega_ii"));
            }
        }
        Ok(())
    }

    /// One control step: measures the state `x` (column `i` is `x_i = (y_i, …, y_i^(p−1))`), tracks
    /// `reference`, and adapts over the control period `dt`.
    ///
    /// Total and atomic: an `Ok` report is finite and leaves every parameter inside M widened by ε*; an error
    /// leaves the parameters, the counters and everything [`Self::control`], [`Self::strengths`] and
    /// [`Self::implication_locations`] read exactly as before. Allocates nothing and never panics.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for NaN or infinity in `x`, `reference` or `dt`, [`Error::NonPositive`] for
    /// `dt ≤ 0`, [`Error::Dimension`] for runtime sizes that differ from the design's, [`Error::Overflow`]
    /// naming the quantity (e, r, f̂, Ĝ, u, σ, V or an adaptation rate) when finite inputs are too large for the
    /// scalar type, [`Error::Singular`] if Ĝ could not be solved.
    pub fn step(
        &mut self,
        x: &OMatrix<T, P, N>,
        reference: &Reference<T, P, N>,
        dt: T,
    ) -> Result<StepReport<'_, T, N, P>> {
        self.step_with(x, reference, dt, &StepOptions::default())
    }

    /// [`Self::step`] with the extensions of [`StepOptions`]: input limits (the returned `u` is limited, the
    /// regressor uses the limited input, and saturated channels adapt by the [`crate::Saturation`] policy) and a
    /// missing measurement (a NaN in `x` holds the control, as [`Self::missing_step`], within this step's limits).
    ///
    /// # Errors
    /// As [`Self::step`]; [`Error::Dimension`] or [`Error::OutOfRange`] for input limits that are not one
    /// positive value per subsystem.
    pub fn step_with(
        &mut self,
        x: &OMatrix<T, P, N>,
        reference: &Reference<T, P, N>,
        dt: T,
        options: &StepOptions<'_, T, N>,
    ) -> Result<StepReport<'_, T, N, P>> {
        if let Some(limits) = options.input_limits {
            check_limits(limits.as_slice(), self.design.subsystems())?;
        }
        if let Some(hold) = options.on_missing
            && x.iter().any(|v| v.partial_cmp(v).is_none())
        {
            self.check_sizes(x, reference)?;
            if let Some(limits) = options.input_limits {
                // The held control obeys this step's limits too.
                limit(&mut self.u, limits, &mut self.saturated);
            }
            return Ok(self.missing_step(hold));
        }
        let Outcome {
            in_deadzone,
            adapted,
            projected,
            supervisor,
            lyapunov,
            saturated,
        } = measured_step(self, x, reference, dt, options)?;
        Ok(StepReport {
            u: &self.u,
            sigma: &self.sigma,
            in_deadzone,
            adapted,
            projected,
            supervisor,
            lyapunov,
            saturated,
            measured: true,
            error: &self.error,
            f_hat: &self.f_hat,
            g_hat: &self.g_supervised,
            r: &self.r,
        })
    }

    /// The body of [`Self::step_with`] for a measured state, from the checks of its inputs to the counters.
    #[inline(always)]
    fn measured_step_inline(
        &mut self,
        x: &OMatrix<T, P, N>,
        reference: &Reference<T, P, N>,
        dt: T,
        options: &StepOptions<'_, T, N>,
    ) -> Result<Outcome<T>> {
        self.check_inputs(x, reference)?;
        positive("dt", dt)?;
        let supervisor = self.control_law(x, reference, true)?;
        let saturated = match options.input_limits {
            Some(limits) => limit(&mut self.next_u, limits, &mut self.saturated),
            None => 0,
        };
        let d = &self.design;

        // σ_i = bᵀ P_i e_i (the last row of P_i) and V = ½ Σ e_iᵀ P_i e_i.
        let mut lyapunov = T::zero();
        let p = d.order();
        for (i, (sigma, pm)) in self
            .next_sigma
            .as_mut_slice()
            .iter_mut()
            .zip(d.riccati.as_slice())
            .enumerate()
        {
            let e = layer_column(self.error.as_slice(), p, i);
            let pe = self.pe.as_mut_slice();
            riccati_product(pm.as_slice(), e, pe);
            *sigma = pe.last().copied().unwrap_or_else(T::zero);
            lyapunov += dot::<T, P>(e, pe) * T::lit(0.5);
        }
        if !self.next_sigma.as_slice().iter().all(|s| s.is_finite()) {
            return Err(Error::Overflow("sigma = b^T P e"));
        }
        if !lyapunov.is_finite() {
            return Err(Error::Overflow("Lyapunov function V = 1/2 e^T P e"));
        }
        let in_deadzone = d.deadzone.holds(self.next_sigma.as_slice());
        // A paused subsystem adapts with σ_i = 0; with every one paused nothing changes.
        let pause = saturated > 0 && options.saturation == Saturation::PauseChannel;
        let pause_all =
            saturated > 0 && (options.saturation == Saturation::PauseAll || (pause && saturated == d.subsystems()));
        let adapted = !in_deadzone && !self.frozen && !pause_all;
        let projected = if adapted {
            let sigma = if pause {
                for ((out, &s), &mark) in self
                    .adapt_sigma
                    .iter_mut()
                    .zip(self.next_sigma.iter())
                    .zip(self.saturated.iter())
                {
                    *out = if mark > T::zero() { T::zero() } else { s };
                }
                &self.adapt_sigma
            } else {
                &self.next_sigma
            };
            let signals = Signals {
                strengths: working(&self.strengths, self.live).as_slice(),
                spreads: self.spread_regressors.as_slice(),
                u: &self.next_u,
                sigma,
            };
            adaptation::update(
                &self.design,
                &mut self.parameters,
                &signals,
                &mut self.radial,
                &mut self.inside,
                dt,
            )?
        } else {
            0
        };

        // Nothing can fail from here: commit.
        self.commit();
        copy_values(self.sigma.as_mut_slice(), self.next_sigma.as_slice());
        self.lyapunov = lyapunov;
        // Saturating: a total restored near u64::MAX stays there rather than overflow (a panic in debug builds).
        let c = &mut self.counters;
        c.steps = c.steps.saturating_add(1);
        c.adaptations = c.adaptations.saturating_add(u64::from(adapted));
        c.deadzone = c.deadzone.saturating_add(u64::from(in_deadzone));
        c.supervisor_interventions = c
            .supervisor_interventions
            .saturating_add(u64::from(supervisor.intervened()));
        c.projections = c.projections.saturating_add(projected as u64);
        c.saturated = c.saturated.saturating_add(u64::from(saturated > 0));
        Ok(Outcome {
            in_deadzone,
            adapted,
            projected,
            supervisor,
            lyapunov,
            saturated,
        })
    }

    /// A control period without a measurement (a sensor dropout): the control is held by `hold`, nothing adapts,
    /// and the period is counted in [`Counters::missing`] (and [`Counters::steps`]). The next measured step
    /// resumes from the parameters as they were. Never fails.
    pub fn missing_step(&mut self, hold: Hold) -> StepReport<'_, T, N, P> {
        if hold == Hold::Zero {
            self.u.fill(T::zero());
        }
        self.counters.steps = self.counters.steps.saturating_add(1);
        self.counters.missing = self.counters.missing.saturating_add(1);
        StepReport {
            u: &self.u,
            sigma: &self.sigma,
            in_deadzone: false,
            adapted: false,
            projected: 0,
            supervisor: Intervention {
                raised: 0,
                coupling_scale: T::one(),
            },
            lyapunov: self.lyapunov,
            saturated: 0,
            measured: false,
            error: &self.error,
            f_hat: &self.f_hat,
            g_hat: &self.g_supervised,
            r: &self.r,
        }
    }

    /// The control `u` for `x` and `reference` with the current parameters, without adapting or counting.
    ///
    /// # Errors
    /// As [`Self::step`]; on error nothing a caller can read changes.
    pub fn evaluate(&mut self, x: &OMatrix<T, P, N>, reference: &Reference<T, P, N>) -> Result<&OVector<T, N>> {
        evaluated(self, x, reference)?;
        Ok(&self.u)
    }

    /// The body of [`Self::evaluate`].
    #[inline(always)]
    fn evaluate_inline(&mut self, x: &OMatrix<T, P, N>, reference: &Reference<T, P, N>) -> Result<()> {
        self.check_inputs(x, reference)?;
        self.control_law(x, reference, true)?;
        self.commit();
        Ok(())
    }

    /// Makes the working firing strengths and control the last step's.
    fn commit(&mut self) {
        self.live = !self.live;
        copy_values(self.u.as_mut_slice(), self.next_u.as_slice());
    }

    /// The firing strengths of the last successful step.
    fn live_strengths(&self) -> &OMatrix<T, M, N> {
        let [first, second] = &self.strengths;
        if self.live { second } else { first }
    }

    fn check_inputs(&self, x: &OMatrix<T, P, N>, reference: &Reference<T, P, N>) -> Result<()> {
        self.check_sizes(x, reference)?;
        // Over slices: nalgebra's matrix iterators do not reduce to a plain loop for runtime sizes.
        all_finite("x", x.as_slice())?;
        all_finite("reference trajectory", reference.trajectory.as_slice())?;
        all_finite("reference feedforward", reference.feedforward.as_slice())?;
        Ok(())
    }

    fn check_sizes(&self, x: &OMatrix<T, P, N>, reference: &Reference<T, P, N>) -> Result<()> {
        let (n, p) = (self.design.subsystems(), self.design.order());
        same_size("x (rows: order p)", p, x.nrows())?;
        same_size("x (columns: subsystems n)", n, x.ncols())?;
        same_size("reference trajectory (rows: order p)", p, reference.trajectory.nrows())?;
        same_size(
            "reference trajectory (columns: subsystems n)",
            n,
            reference.trajectory.ncols(),
        )?;
        same_size("reference feedforward (subsystems n)", n, reference.feedforward.len())?;
        Ok(())
    }

    /// Layers 1-4: e, a_i, s_i, f̂, Ĝ, the supervisor (unless `supervise` is false) and u = Ĝ⁻¹(f̂ + r) (32),
    /// into the working buffers (`next_u` for u).
    ///
    /// # Errors
    /// [`Error::Overflow`] naming e, r, f̂, Ĝ or u when a finite input overflows; [`Error::Singular`].
    #[cfg_attr(feature = "std", inline(always))] // Into the dispatched step (see `measured_step`).
    fn control_law(
        &mut self,
        x: &OMatrix<T, P, N>,
        reference: &Reference<T, P, N>,
        supervise: bool,
    ) -> Result<Intervention<T>> {
        let d = &self.design;
        let theta = &self.parameters;
        let m = d.rules();
        let n = d.subsystems();
        for ((e, &xv), &rv) in self
            .error
            .as_mut_slice()
            .iter_mut()
            .zip(x.as_slice())
            .zip(reference.trajectory.as_slice())
        {
            *e = xv - rv;
        }
        let strengths = working_mut(&mut self.strengths, self.live);

        let state = x.as_slice();
        for (i, rb) in d.rule_bases.iter().enumerate() {
            if d.shared && i > 0 {
                break;
            }
            let range = i * m..(i + 1) * m;
            if let Some(a) = strengths.as_mut_slice().get_mut(range.clone()) {
                rb.tensor_product(state, a);
                if self.spreads_active
                    && let Some(s) = self.spread_regressors.as_mut_slice().get_mut(range)
                {
                    d.shape.spread_regressors(a, s);
                }
            }
        }

        // rhs = f̂ + r, and Ĝ row by row: θc_i · a_i and the ω_ij · a_i in passes over a_i that share its loads.
        // In the symmetric variant ω_ji = ω_ij bit for bit and the rule base is shared, so Ĝ_ji = Ĝ_ij is copied
        // rather than computed again.
        let strengths = strengths.as_slice();
        let spreads = self.spread_regressors.as_slice();
        for i in 0..n {
            let column = strength_column(d.shared, i);
            let a = layer_column(strengths, m, column);
            let first = if d.symmetric { i } else { 0 };
            for j in 0..first {
                self.g_hat[(i, j)] = self.g_hat[(j, i)];
            }
            // Column 0 is θc_i, column t ≥ 1 is ω_ij with j = first + t − 1.
            let mut centre_dot = T::zero();
            let g_hat = &mut self.g_hat;
            layer_dots::<T, M>(
                a,
                1 + n - first,
                |t| match t {
                    0 => layer_column(theta.theta_c.as_slice(), m, i),
                    _ => layer_column(theta.omega.as_slice(), m, i * n + first + t - 1),
                },
                |t, value| match t {
                    0 => centre_dot = value,
                    _ => {
                        let j = first + t - 1;
                        // `get_mut`: an index the optimiser cannot bound would bring a panic into the loop.
                        if let Some(slot) = g_hat.get_mut((i, j)) {
                            *slot = g_hat_from(value, i == j);
                        }
                    }
                },
            );
            let spread_term = self.spreads_active.then(|| {
                (
                    layer_column(theta.theta_a.as_slice(), m, i),
                    layer_column(spreads, m, column),
                )
            });
            let f_hat = f_hat_from::<T, M>(centre_dot, spread_term);
            let p = d.order();
            let alpha = layer_column(d.alpha.as_slice(), p, i);
            let e = layer_column(self.error.as_slice(), p, i);
            let r = reference.feedforward[i] - dot::<T, P>(alpha, e);
            let rhs = f_hat + r;
            // One test on the hot path; which term overflowed is found only when one did (e enters r).
            if !rhs.is_finite() {
                return Err(Error::Overflow(if !e.iter().all(|v| v.is_finite()) {
                    "tracking error e = x - reference trajectory"
                } else if !r.is_finite() {
                    "r = y_d^(p) - alpha . e of (24)"
                } else if !f_hat.is_finite() {
                    "f^ of (25)"
                } else {
                    "f^ + r of (32)"
                }));
            }
            self.rhs[i] = rhs;
            if let Some(slot) = self.f_hat.get_mut(i) {
                *slot = f_hat;
            }
            if let Some(slot) = self.r.get_mut(i) {
                *slot = r;
            }
        }
        if !self.g_hat.as_slice().iter().all(|g| g.is_finite()) {
            return Err(Error::Overflow("decoupling matrix G^ of (27), (30)"));
        }
        let intervention = if supervise {
            d.supervisor
                .supervise(&mut self.g_hat, &mut self.scratch, &mut self.vectors)
        } else {
            Intervention {
                raised: 0,
                coupling_scale: T::one(),
            }
        };
        copy_values(self.g_supervised.as_mut_slice(), self.g_hat.as_slice());
        copy_values(self.next_u.as_mut_slice(), self.rhs.as_slice());
        if !solve_in_place(&mut self.g_hat, &mut self.next_u) {
            return Err(Error::Singular("decoupling matrix G^ after the supervisor"));
        }
        if !self.next_u.as_slice().iter().all(|v| v.is_finite()) {
            return Err(Error::Overflow("control u = G^-1 (f^ + r) of (32)"));
        }
        Ok(intervention)
    }

    /// The cascade view of §4.2, (26)-(31), for inspection: u0 = D̂⁻¹(f̂ + r), W = −(I + Ĉ⁻¹D̂)⁻¹ and the
    /// cascade's output `(I + W) u0`, next to `u` of (32). Unsupervised Ĝ = D̂ + Ĉ; no adaptation, and nothing a
    /// caller can read changes.
    ///
    /// # Errors
    /// As [`Self::step`]; [`Error::Singular`] if D̂ or Ĝ is singular. `w` and `cascade_u` are `None` where Ĉ is
    /// singular (always for n = 1, Ĉ = 0).
    pub fn cascade(&mut self, x: &OMatrix<T, P, N>, reference: &Reference<T, P, N>) -> Result<Cascade<T, N>> {
        self.check_inputs(x, reference)?;
        self.control_law(x, reference, false)?;
        let n = self.design.subsystems();
        let g = self.g_rebuilt();
        let rhs = self.rhs.clone();
        let dn = N::from_usize(n);
        let mut d = OMatrix::<T, N, N>::zeros_generic(dn, dn);
        let mut c = g.clone();
        for i in 0..n {
            d[(i, i)] = g[(i, i)];
            c[(i, i)] = T::zero();
        }
        let mut u0 = rhs.clone();
        for i in 0..n {
            finite("D^ diagonal", d[(i, i)])?;
            if d[(i, i)] == T::zero() {
                return Err(Error::Singular("D^ (the diagonal of G^)"));
            }
            u0[i] /= d[(i, i)];
        }
        // W = −(I + Ĉ⁻¹D̂)⁻¹, column by column.
        let mut w = None;
        let mut cascade_u = None;
        let mut c_inv_d = d.clone();
        let mut ok = n > 1;
        for j in 0..n {
            let mut col = d.column(j).into_owned();
            ok = ok && solve_in_place(&mut c.clone(), &mut col);
            c_inv_d.set_column(j, &col);
        }
        if ok {
            let identity = OMatrix::<T, N, N>::identity_generic(dn, dn);
            let mut wm = identity.clone();
            let inner = &identity + &c_inv_d;
            for j in 0..n {
                let mut col = identity.column(j).into_owned();
                ok = ok && solve_in_place(&mut inner.clone(), &mut col);
                wm.set_column(j, &(-col));
            }
            if ok {
                cascade_u = Some((&identity + &wm) * &u0);
                w = Some(wm);
            }
        }
        Ok(Cascade {
            d,
            c,
            u0,
            w,
            cascade_u,
            u: self.next_u.clone(),
        })
    }

    fn g_rebuilt(&self) -> OMatrix<T, N, N> {
        let d = &self.design;
        let n = d.subsystems();
        let dn = N::from_usize(n);
        let m = d.rules();
        OMatrix::from_fn_generic(dn, dn, |i, j| {
            let a = layer_column(
                working(&self.strengths, self.live).as_slice(),
                m,
                strength_column(d.shared, i),
            );
            let omega = layer_column(self.parameters.omega.as_slice(), m, i * n + j);
            g_hat_entry::<T, M>(omega, a, i == j)
        })
    }
}

/// What a measured step found, for its [`StepReport`].
struct Outcome<T> {
    in_deadzone: bool,
    adapted: bool,
    projected: usize,
    supervisor: Intervention<T>,
    lyapunov: T,
    saturated: usize,
}

/// [`Controller::step_with`] for a measured state: the whole step in one function, so that with `std` it is
/// compiled also for AVX2 and the copy for the CPU found at run time is chosen once per step, rather than in each
/// of its small loops. Its kernels keep their own dispatch (FMA, AVX-512), each dispatcher inlined here: a feature
/// test and a direct call of the kernel's copy. The same operations in the same order: the same bits. Not for FMA:
/// its copy of the robot's step was slower.
#[cfg_attr(feature = "std", multiversion::multiversion(targets("x86_64+avx2")))]
#[cfg_attr(not(feature = "std"), inline(always))]
fn measured_step<T, N, P, K, L, M>(
    controller: &mut Controller<T, N, P, K, L, M>,
    x: &OMatrix<T, P, N>,
    reference: &Reference<T, P, N>,
    dt: T,
    options: &StepOptions<'_, T, N>,
) -> Result<Outcome<T>>
where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    controller.measured_step_inline(x, reference, dt, options)
}

/// [`Controller::evaluate`], dispatched as [`measured_step`].
#[cfg_attr(feature = "std", multiversion::multiversion(targets("x86_64+avx2")))]
#[cfg_attr(not(feature = "std"), inline(always))]
fn evaluated<T, N, P, K, L, M>(
    controller: &mut Controller<T, N, P, K, L, M>,
    x: &OMatrix<T, P, N>,
    reference: &Reference<T, P, N>,
) -> Result<()>
where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    controller.evaluate_inline(x, reference)
}

/// `P_i e_i` into `pe` (`P_i` column-major, `p × p`, `e` and `pe` `p` long), column by column in the order of
/// nalgebra's `mul_to` (the same bits): `pm * e` would allocate, and nalgebra's views cost a loop per entry, for
/// runtime sizes. The first column is split off, which spares a test per entry (a robot step 66 instructions, a
/// pendulum step 33 fewer than a select per entry with `P_i` through nalgebra's iterator).
#[inline(always)]
fn riccati_product<T: Real>(pm: &[T], e: &[T], pe: &mut [T]) {
    let p = e.len();
    if let (Some((&e0, e_rest)), Some((first, rest))) = (e.split_first(), pm.split_at_checked(p)) {
        for (out, &entry) in pe.iter_mut().zip(first) {
            *out = e0 * entry;
        }
        // `max(1)`: p ≥ 1 here, but the bound keeps `chunks_exact`'s panic out of the step.
        for (&ec, column) in e_rest.iter().zip(rest.chunks_exact(p.max(1))) {
            for (out, &entry) in pe.iter_mut().zip(column) {
                *out = ec * entry + *out;
            }
        }
    }
}

/// Copies `source` into `destination` (buffers of one size): nalgebra's `copy_from` tests the shapes, a panic
/// path, and copies entry by entry through its strides.
#[inline(always)]
fn copy_values<T: Copy>(destination: &mut [T], source: &[T]) {
    for (out, &value) in destination.iter_mut().zip(source) {
        *out = value;
    }
}

/// The working buffer of a pair whose other half is `live`.
#[inline(always)]
fn working<X>(pair: &[X; 2], live: bool) -> &X {
    let [first, second] = pair;
    if live { first } else { second }
}

/// [`working`], mutable.
#[inline(always)]
fn working_mut<X>(pair: &mut [X; 2], live: bool) -> &mut X {
    let [first, second] = pair;
    if live { first } else { second }
}

/// The four-layer network's last layer seen as the cascade (26), (28)-(29), for inspection and tests.
#[derive(Clone, Debug, PartialEq)]
pub struct Cascade<T, N>
where
    T: Real,
    N: Dim,
    DefaultAllocator: nalgebra::allocator::Allocator<N, N> + nalgebra::allocator::Allocator<N>,
{
    /// D̂, the diagonal of Ĝ (27).
    pub d: OMatrix<T, N, N>,
    /// Ĉ, the off-diagonal part of Ĝ (30).
    pub c: OMatrix<T, N, N>,
    /// u0 = D̂⁻¹ (f̂ + r), the decentralised FS-RCAs' output (26).
    pub u0: OVector<T, N>,
    /// W = −(I + Ĉ⁻¹ D̂)⁻¹ (29), where Ĉ is invertible.
    pub w: Option<OMatrix<T, N, N>>,
    /// (I + W) u0 (28), where W exists.
    pub cascade_u: Option<OVector<T, N>>,
    /// u = Ĝ⁻¹ (f̂ + r) (32).
    pub u: OVector<T, N>,
}

/// `Ok(())` if `parameters` fit `design`: its sizes, finite, inside M widened by ε* (every step of either
/// projection ends there, so every state a controller reaches restores), symmetric credits for (39).
fn check_parameters<T, N, P, K, L, M>(design: &Design<T, N, P, K, L, M>, parameters: &Parameters<T, N, M>) -> Result<()>
where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    same_size("parameters (subsystems)", design.subsystems(), parameters.subsystems())?;
    same_size("parameters (rules)", design.rules(), parameters.rules())?;
    all_finite("theta_c", parameters.theta_c.iter())?;
    all_finite("theta_a", parameters.theta_a.iter())?;
    all_finite("omega", parameters.omega.iter())?;
    let b = design.bounds;
    within("theta_c", parameters.theta_c.iter(), b.centres + b.boundary_layer)?;
    within("theta_a", parameters.theta_a.iter(), b.spreads + b.boundary_layer)?;
    within("omega", parameters.omega.iter(), b.credits + b.boundary_layer)?;
    if design.symmetric && !parameters.credits_symmetric() {
        return Err(Error::Inconsistent(
            "the symmetric variant (39) needs omega_ij = omega_ji exactly",
        ));
    }
    Ok(())
}

/// Whether the spread regressors are computed: the spreads adapt, or some spread θa is not zero.
fn spreads_active<'a, T: Real>(adapt_spreads: bool, theta_a: impl IntoIterator<Item = &'a T>) -> bool {
    adapt_spreads || theta_a.into_iter().any(|&v| v != T::zero())
}

/// `Ok(())` if every value lies in `[−limit, limit]`.
fn within<'a, T: Real>(name: &'static str, values: impl IntoIterator<Item = &'a T>, limit: T) -> Result<()> {
    match values.into_iter().find(|v| v.abs() > limit) {
        Some(&v) => Err(Error::OutOfRange {
            name,
            value: v.to_f64(),
            min: -limit.to_f64(),
            max: limit.to_f64(),
        }),
        None => Ok(()),
    }
}

/// The type of `omega`'s column dimension, for users naming it.
pub type CreditColumns<N> = DimProd<N, N>;

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    #[test]
    fn riccati_product_has_the_bits_of_nalgebra() {
        // Entries of every kind (NaN stays NaN, ±∞, signed zeros, tiny and large values) in P and e, p = 1 … 5:
        // the split loop against nalgebra's product and against the loop it replaced, a select per entry.
        let special = [
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            1e-300,
            -1e300,
            1.0,
        ];
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for seed in 0..400usize {
            let p = 1 + seed % 5;
            let value = |k: usize| {
                let h = (seed * 7919 + k * 104_729) % 2003;
                if seed.is_multiple_of(4) && h.is_multiple_of(11) {
                    special[h % special.len()]
                } else {
                    h as f64 / 997.0 - 1.0
                }
            };
            let pm = DMatrix::from_fn(p, p, |r, c| value(r * p + c));
            let e = DVector::from_fn(p, |r, _| value(100 + r));
            let mut found = vec![7.0; p];
            riccati_product(pm.as_slice(), e.as_slice(), &mut found);
            let mut select = vec![7.0; p];
            for (c, (&ec, column)) in e.iter().zip(pm.as_slice().chunks_exact(p)).enumerate() {
                for (out, &entry) in select.iter_mut().zip(column) {
                    *out = if c == 0 { ec * entry } else { ec * entry + *out };
                }
            }
            assert_eq!(bits(&found), bits(&select), "seed {seed}");
            let reference = &pm * &e;
            let nan_free = found.iter().all(|v| !v.is_nan());
            if nan_free {
                assert_eq!(bits(&found), bits(reference.as_slice()), "seed {seed}");
            } else {
                assert_eq!(
                    found.iter().map(|v| v.is_nan()).collect::<Vec<_>>(),
                    reference.iter().map(|v| v.is_nan()).collect::<Vec<_>>()
                );
            }
        }
        // p = 0 writes nothing.
        let mut empty: [f64; 0] = [];
        riccati_product(&[], &[], &mut empty);
    }
}
