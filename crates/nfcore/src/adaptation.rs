//! The deadzone adaptation law (34)-(39) with projection onto the parameter box M (docs/design.md §4).
//!
//! ```text
//! θ̇_i = R_i⁻¹ w_i σ_i,   σ_i = bᵀ P_i e_i,   w_i = (−a_i, s_i, a_i u_1, …, a_i u_n)        (34)
//! θ̇   = 0                while Σ_i σ_i² ≤ d_0²                                            (36)
//! ```
//!
//! Projection keeps θ in M widened by the boundary layer ε*:
//! - [`Projection::Componentwise`] (the default): each component moving outward beyond its bound has its rate
//!   scaled by `1 − min(1, (|θ_k| − M_k)/ε*)`. With diagonal R this keeps the Lyapunov argument of Theorem 1 and
//!   bounds every parameter; after the Euler step the component is clamped to `M_k + ε*`, so the bound holds in
//!   discrete time too.
//! - [`Projection::Radial`]: the paper's (36)-(37), `θ̇_i ← (I − d_M θ_⊥ θ_⊥ᵀ) θ̇_i` with
//!   `d_M = min(1, dist(θ_i, M_i)/ε*)` when `θ_iᵀ θ̇_i > 0`. A radial projection does not keep a box: it is provided
//!   for fidelity and does not clamp.
//!
//! The update is integrated by forward Euler at the control period, `θ_{k+1} = θ_k + Δt θ̇(t_k)`: the plain
//! discrete form of (34), using the regressor of the control just applied.

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, DimMul, DimProd, OMatrix, OVector, U1};

use crate::design::Design;
use crate::dims::ControllerAllocator;
use crate::error::{Error, Result, finite, positive};
use crate::estimate::{centre_gain, layer_column, strength_column};
use crate::parameters::Parameters;
use crate::real::Real;

/// How the update is kept inside the parameter box M.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Projection {
    /// Smooth projection per component onto the box widened by ε*; keeps every bound (the default).
    #[default]
    Componentwise,
    /// The paper's radial projection (36)-(37), per subsystem.
    Radial,
}

/// The box M of (36): `|θc| ≤ centres`, `|θa| ≤ spreads`, `|ω| ≤ credits`, and the boundary layer ε*.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds<T> {
    /// Bound on each `θc = ω c_u` component.
    pub centres: T,
    /// Bound on each `θa = a_LR` component.
    pub spreads: T,
    /// Bound on each credit `ω_ij` component.
    pub credits: T,
    /// The boundary layer ε* > 0 of (37).
    pub boundary_layer: T,
}

impl<T: Real> Bounds<T> {
    /// Checks that every bound and ε* is finite and positive.
    ///
    /// # Errors
    /// [`crate::Error::NonPositive`] or [`crate::Error::NonFinite`] naming the bound.
    pub fn validate(&self) -> Result<()> {
        positive("bound on theta_c", self.centres)?;
        positive("bound on theta_a", self.spreads)?;
        positive("bound on omega", self.credits)?;
        positive("boundary layer eps*", self.boundary_layer)?;
        Ok(())
    }
}

/// The deadzone of (36): adaptation runs only while `Σ_i σ_i² > d_0²`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Deadzone<T> {
    size: T,
}

impl<T: Real> Deadzone<T> {
    /// A deadzone of size `d_0 ≥ 0` (0 adapts whenever the error is nonzero).
    ///
    /// # Errors
    /// [`crate::Error::NonFinite`] or [`crate::Error::OutOfRange`] for a negative size.
    pub fn new(size: T) -> Result<Self> {
        finite("deadzone d0", size)?;
        if size < T::zero() {
            return Err(crate::Error::OutOfRange {
                name: "deadzone d0",
                value: size.to_f64(),
                min: 0.0,
                max: f64::INFINITY,
            });
        }
        Ok(Self { size })
    }

    /// The size `d_0`.
    pub fn size(&self) -> T {
        self.size
    }

    /// Whether `Σ σ_i² ≤ d_0²`, i.e. adaptation holds still (36).
    #[inline]
    pub fn holds<'a>(&self, sigma: impl IntoIterator<Item = &'a T>) -> bool
    where
        T: 'a,
    {
        let sum = sigma.into_iter().fold(T::zero(), |acc, &s| acc + s * s);
        sum <= self.size * self.size
    }
}

/// One forward-Euler step of a component `θ` by `step` (Δt times its rate, which has the rate's sign), with the
/// component-wise projection onto `|θ| ≤ bound + ε*`. Returns whether the projection changed the step.
///
/// Written with selects rather than early exits so that [`step_column`] vectorises; `1/ε*` and
/// `M + ε*` come computed once from the caller, a multiplication instead of a division per component.
#[inline(always)]
fn step_componentwise<T: Real>(theta: &mut T, step: T, bound: T, inverse_layer: T, limit: T) -> bool {
    let value = *theta;
    let excess = value.abs() - bound;
    // `&`, not `&&`: both tests are cheap, and a branch would stop the loops from vectorising.
    let outward = (excess > T::zero()) & (value * step > T::zero());
    // min(excess/ε*, 1) as a select: the same value, but `min` does not vectorise on baseline x86-64.
    let depth = excess * inverse_layer;
    let depth = if depth < T::one() { depth } else { T::one() };
    let step = if outward { step * (T::one() - depth) } else { step };
    let next = value + step;
    *theta = clamp_to_box(next, limit);
    outward | (next.abs() > limit)
}

/// [`step_componentwise`] of a component beyond its bound (`|θ| > bound`) on `no_std` targets (no vector unit): the
/// same value, and whether the projection changed the step and whether the component ends beyond the bound,
/// decided by the direction first.
/// Moving outward, its step is scaled by `1 − min(depth, 1) ≥ 0`, so it moves outward or stays and ends beyond the
/// bound (clamped, at `bound + ε*`, which the caller's test of the steps makes larger than the bound): no test of
/// its end but the clamp's. Moving inward it takes the plain step, the projection acting only through the clamp.
/// The clamp is taken only when the step leaves the widened box (or is NaN, which the clamp puts on `−limit` as
/// before).
#[inline(always)]
fn step_outside_directed<T: Real>(theta: &mut T, step: T, bound: T, inverse_layer: T, limit: T) -> (usize, usize) {
    let value = *theta;
    if value * step > T::zero() {
        let depth = (value.abs() - bound) * inverse_layer;
        let depth = if depth < T::one() { depth } else { T::one() };
        let next = value + step * (T::one() - depth);
        // Inside [−limit, limit] the clamp is the identity; out of line, it stays a branch the usual step skips
        // (selected, it cost 14 instructions a component on a Cortex-M4F).
        *theta = if next.abs() <= limit {
            next
        } else {
            clamped(next, limit)
        };
        (1, 1)
    } else {
        let next = value + step;
        if next.abs() <= limit {
            *theta = next;
            (0, usize::from(next.abs() > bound))
        } else {
            *theta = clamp_to_box(next, limit);
            (usize::from(next.abs() > limit), usize::from(theta.abs() > bound))
        }
    }
}

/// [`clamp_to_box`] out of line, for the rare step that leaves the widened box.
#[cold]
#[inline(never)]
fn clamped<T: Real>(value: T, limit: T) -> T {
    clamp_to_box(value, limit)
}

/// `value` clamped to `[−limit, limit]` as two selects, written so that NaN lands on `−limit`: whatever reaches
/// it, a parameter leaves the update inside the widened box. Each select is the form of `maxpd`/`minpd` (a strict
/// comparison, the second operand on NaN), so the loops vectorise as before.
#[inline(always)]
fn clamp_to_box<T: Real>(value: T, limit: T) -> T {
    let low = if value > -limit { value } else { -limit };
    if low < limit { low } else { limit }
}

/// One column of the component-wise update: [`step_componentwise`] for every component of `values` with the
/// matching step of `steps` (Δt times its rate); returns how many the projection changed. `top` is an upper bound
/// on every `|θ_k|` before the step (see [`Inside`]), and is set for after it.
///
/// The box is tested once per column rather than per component: when the column is inside (`top ≤ bound`) and
/// `step_bound` (an upper bound on every `|step|`) cannot carry a component past `bound + ε*`, no
/// component moves outward beyond its bound and none reaches the clamp, so the projection is the identity and the
/// step is the plain Euler step, bit for bit the value the projected form computes. When the bound moved by the
/// step still lies inside the box, it is the new `top` and no component is tested at all; otherwise the step
/// measures every component's end (see [`Ends`]) and sets `top` from the result. Every other
/// column takes the projected form. Both are loops of selects, which vectorise.
#[inline(always)]
fn step_column<T: Real>(
    values: &mut [T],
    steps: impl Iterator<Item = T>,
    step_bound: T,
    top: &mut T,
    bound: T,
    layer: T,
) -> usize {
    step_column_pair(values, None, steps, step_bound, top, bound, layer, COUNTS)
}

/// The measure of the tested plain step (see [`Ends`]): counts on the hosts, the largest end on `no_std` targets.
const COUNTS: bool = cfg!(feature = "std");

/// [`step_column`], with the stepped values also written to `mirror` (of the same length) when there is one:
/// the symmetric variant's column ω_ji, which takes the values of ω_ij in the same pass; the form of the tested
/// plain step's measure chosen by `counts` ([`COUNTS`] but in the tests, which run both).
#[inline(always)]
#[allow(clippy::too_many_arguments)] // The column, its mirror, its steps and bound, its top, the box, the measure.
fn step_column_pair<T: Real>(
    values: &mut [T],
    mirror: Option<&mut [T]>,
    steps: impl Iterator<Item = T>,
    step_bound: T,
    top: &mut T,
    bound: T,
    layer: T,
    counts: bool,
) -> usize {
    let limit = bound + layer;
    // The margin covers the rounding of each step (a sum of at most two products), of its sum with θ_k and of
    // this test.
    let margin = T::one() + T::lit(16.0) * T::default_epsilon();
    let reach = (*top + step_bound) * margin;
    let slack = slack_level(bound);
    // How many components end outside the box, in the paths below the tested plain step (an `|=` of comparisons
    // vectorises worse than a count).
    let mut outside = 0;
    let mut projected = 0;
    if *top <= bound && reach <= bound {
        // |θ_k| ≤ top ≤ bound and |step| ≤ step_bound, so |θ_k + step| ≤ reach ≤ bound: no test needed.
        match mirror {
            Some(mirror) => {
                for ((value, other), step) in values.iter_mut().zip(mirror.iter_mut()).zip(steps) {
                    let next = *value + step;
                    *value = next;
                    *other = next;
                }
            }
            None => {
                for (value, step) in values.iter_mut().zip(steps) {
                    *value += step;
                }
            }
        }
        *top = reach;
        return 0;
    }
    if *top <= bound && reach <= limit {
        // |θ_k + step| ≤ reach ≤ bound + ε*: no clamp needed, each end measured for the next `top`.
        let mut ends = Ends::new(counts);
        match mirror {
            Some(mirror) => {
                for ((value, other), step) in values.iter_mut().zip(mirror.iter_mut()).zip(steps) {
                    let next = *value + step;
                    *value = next;
                    *other = next;
                    ends.add(next.abs(), bound, slack);
                }
            }
            None => {
                for (value, step) in values.iter_mut().zip(steps) {
                    let next = *value + step;
                    *value = next;
                    ends.add(next.abs(), bound, slack);
                }
            }
        }
        *top = ends.top(bound, slack);
        return 0;
    }
    if (bound + step_bound) * margin <= limit {
        // Some component may lie beyond its bound (`top > bound`, as `reach ≤ limit` would hold otherwise): those
        // take the projected form, every other one the plain step (|θ_k| ≤ bound, so it does not move outward and
        // |θ_k + step| ≤ (bound + step bound)(1 + 16ε) ≤ bound + ε*), the value the
        // projected form computes for it. The usual case once a column has left M: a few components outside.
        // On `no_std` targets (no vector unit) the components that were inside are tested only when none of the
        // others still lies outside, in a second pass: a step of the pendulum's column of spreads with ten
        // components beyond its bound costs 110 instructions less on a Cortex-M4F. On the hosts a branch per
        // component keeps the loop out of the vector unit: every component takes the projected form there (a
        // robot step with its five columns at the box's edge, 19 775 → 14 460 instructions).
        (projected, outside) = if cfg!(feature = "std") {
            step_projected(values, steps, bound, layer)
        } else {
            step_partly_outside(values, steps, bound, layer)
        };
    } else if *top <= bound {
        // |θ_k| ≤ top ≤ bound: no component lies beyond its bound, so none moves outward and the projection is the
        // identity; only the clamp can act. The projected form's values and count, without its other tests.
        for (value, step) in values.iter_mut().zip(steps) {
            let next = *value + step;
            *value = clamp_to_box(next, limit);
            projected += usize::from(next.abs() > limit);
            outside += usize::from(value.abs() > bound);
        }
    } else {
        (projected, outside) = step_projected(values, steps, bound, layer);
    }
    // Not tested against the slack level (a column at the box's edge would pay for it on every step): the next
    // step tests the column again if it is inside.
    if let Some(mirror) = mirror {
        for (other, &value) in mirror.iter_mut().zip(values.iter()) {
            *other = value;
        }
    }
    *top = if outside == 0 { bound } else { unknown_top() };
    projected
}

/// What the tested plain step of [`step_column_pair`] learns of a column's ends `|θ_k|`, for its next `top`. With
/// `counts` (the hosts) how many lie above the bound and above [`slack_level`]: two counts, which vectorise, where
/// a maximum does not. Without (`no_std` targets, no vector unit) the largest, which costs what one count costs
/// there and is the tighter `top`: a column that sits between the slack level and the bound takes its next steps
/// untested instead of testing every step (a pendulum step on a Cortex-M4F, 25 components, costs about 270
/// instructions more tested than untested).
struct Ends<T> {
    counts: bool,
    outside: usize,
    above: usize,
    largest: T,
}

impl<T: Real> Ends<T> {
    #[inline(always)]
    fn new(counts: bool) -> Self {
        Self {
            counts,
            outside: 0,
            above: 0,
            largest: T::zero(),
        }
    }

    #[inline(always)]
    fn add(&mut self, magnitude: T, bound: T, slack: T) {
        if self.counts {
            self.outside += usize::from(magnitude > bound);
            self.above += usize::from(magnitude > slack);
        } else if magnitude > self.largest {
            self.largest = magnitude;
        }
    }

    /// An upper bound on every `|θ_k|` added, or [`unknown_top`] if one lies above the bound.
    #[inline(always)]
    fn top(&self, bound: T, slack: T) -> T {
        match (self.counts, self.outside, self.above) {
            (true, 0, 0) => slack,
            (true, 0, _) => bound,
            (true, _, _) => unknown_top(),
            (false, _, _) if self.largest <= bound => self.largest,
            (false, _, _) => unknown_top(),
        }
    }
}

/// The projected form, [`step_componentwise`], of every component of a column, in selects, which vectorise:
/// returns how many components the projection changed and how many end outside the bound.
#[inline(always)]
fn step_projected<T: Real>(values: &mut [T], steps: impl Iterator<Item = T>, bound: T, layer: T) -> (usize, usize) {
    let (limit, inverse_layer) = (bound + layer, T::one() / layer);
    let (mut projected, mut outside) = (0, 0);
    for (value, step) in values.iter_mut().zip(steps) {
        projected += usize::from(step_componentwise(value, step, bound, inverse_layer, limit));
        outside += usize::from(value.abs() > bound);
    }
    (projected, outside)
}

/// The column step of [`step_column_pair`] on `no_std` targets for a column with components beyond its bound and
/// steps that cannot carry any other past `bound + ε*`: returns how many components the projection changed and
/// how many end outside the bound. A component beyond the bound takes [`step_outside_directed`], one inside the
/// plain step, and only those that were beyond the bound have their ends tested, the others only when none of
/// those still is (the second count is then zero exactly when no component ends outside, which is all the
/// column's flag needs).
#[inline(always)]
fn step_partly_outside<T: Real>(
    values: &mut [T],
    steps: impl Iterator<Item = T>,
    bound: T,
    layer: T,
) -> (usize, usize) {
    let (limit, inverse_layer) = (bound + layer, T::one() / layer);
    let (mut projected, mut outside) = (0, 0);
    // A branch per component, and the end of a component moving outward not tested (see `step_outside_directed`).
    for (value, step) in values.iter_mut().zip(steps) {
        if value.abs() > bound {
            let (changed, ends_outside) = step_outside_directed(value, step, bound, inverse_layer, limit);
            projected += changed;
            outside += ends_outside;
        } else {
            *value += step;
        }
    }
    if outside == 0 {
        // Only the components that were beyond the bound were tested.
        outside = values.iter().filter(|v| v.abs() > bound).count();
    }
    (projected, outside)
}

/// The level below the bound that a column's components are tested against when they are tested: a column whose
/// components all lie below it takes that many plain steps, without a test, as its steps need to move a
/// component by the difference (an eighth of the bound).
#[inline(always)]
fn slack_level<T: Real>(bound: T) -> T {
    bound - bound * T::lit(0.125)
}

/// The `top` of a column with a component outside the box, or not known: larger than any bound.
#[inline(always)]
fn unknown_top<T: Real>() -> T {
    T::max_value().unwrap_or_else(|| T::one() / T::zero())
}

/// For each column of θc, θa and ω an upper bound on its `|θ_k|`, for the once-per-column test of
/// [`step_column`]: the column lies wholly inside the box M when it is at most the bound (ε* not counted), and
/// takes plain steps without a test while the steps' bounds keep it there. Kept next to the parameters by the
/// controller: computed whenever they are replaced (the largest `|θ_k|`) and updated by every component-wise step
/// (the radial projection neither reads nor keeps it).
#[derive(Clone, Debug)]
pub(crate) struct Inside<T, N>
where
    T: Real,
    N: Dim,
    DefaultAllocator: Allocator<N> + Allocator<N, N>,
{
    centres: OVector<T, N>,
    spreads: OVector<T, N>,
    /// Entry `(i, j)` is column ω_ij.
    credits: OMatrix<T, N, N>,
}

impl<T, N> Inside<T, N>
where
    T: Real,
    N: DimMul<N>,
    DefaultAllocator: Allocator<N> + Allocator<N, N>,
{
    /// No column known to be inside: every step projects component-wise.
    pub(crate) fn none(n: N) -> Self {
        Self {
            centres: OVector::from_element_generic(n, U1, unknown_top()),
            spreads: OVector::from_element_generic(n, U1, unknown_top()),
            credits: OMatrix::from_element_generic(n, n, unknown_top()),
        }
    }

    /// The largest `|θ_k|` of each column of `theta`.
    pub(crate) fn of<M>(theta: &Parameters<T, N, M>) -> Self
    where
        M: Dim,
        DefaultAllocator: Allocator<M, N> + Allocator<M, DimProd<N, N>>,
    {
        let n = N::from_usize(theta.subsystems());
        let largest = |values: &[T]| {
            values
                .iter()
                .fold(T::zero(), |top, v| if v.abs() > top { v.abs() } else { top })
        };
        let m = theta.rules();
        Self {
            centres: OVector::from_fn_generic(n, U1, |i, _| largest(layer_column(theta.theta_c.as_slice(), m, i))),
            spreads: OVector::from_fn_generic(n, U1, |i, _| largest(layer_column(theta.theta_a.as_slice(), m, i))),
            credits: OMatrix::from_fn_generic(n, n, |i, j| largest(theta.credits(i, j).unwrap_or(&[]))),
        }
    }
}

/// The distance from `θ` to the box `|θ_k| ≤ bound_k`, squared, accumulated component by component.
#[inline]
fn box_excess_squared<T: Real>(theta: T, bound: T) -> T {
    let excess = (theta.abs() - bound).max(T::zero());
    excess * excess
}

/// The radial factor `d_M θ_iᵀ θ̇_i / |θ_i|²` of (36)-(37): the update becomes `θ̇ − factor · θ`.
///
/// `dot` is `θ_iᵀ θ̇_i`, `norm_squared` is `|θ_i|²` and `distance` is `dist(θ_i, M_i)`.
#[inline]
fn radial_factor<T: Real>(dot: T, norm_squared: T, distance: T, layer: T) -> T {
    if dot <= T::zero() || norm_squared <= T::zero() || distance <= T::zero() {
        return T::zero();
    }
    (distance / layer).min(T::one()) * dot / norm_squared
}

/// What one update of (34) reads besides the parameters: the layer-2 buffers and the signals of this step.
pub(crate) struct Signals<'a, T, N>
where
    T: Real,
    N: Dim,
    DefaultAllocator: Allocator<N>,
{
    /// The firing strengths, `m × columns` (one column when the rule base is shared).
    pub(crate) strengths: &'a [T],
    /// The spread regressors, laid out like `strengths`.
    pub(crate) spreads: &'a [T],
    /// The control `u` of (32) that enters the regressor.
    pub(crate) u: &'a OVector<T, N>,
    /// σ_i = bᵀ P_i e_i.
    pub(crate) sigma: &'a OVector<T, N>,
}

/// One forward-Euler step of the whole update law (34), with the deadzone (36) already passed: θ̇_i = R_i⁻¹ w_i σ_i
/// with `w_i = (−a_i, s_i, a_i u_1, …, a_i u_n)`, projected by the design's [`Projection`], and in the symmetric
/// variant (39) the mean of the rates of ω_ij and ω_ji written to both. `radial` is the workspace of the radial
/// factors, `inside` the bounds on the columns (see [`Inside`]), kept up to date. Returns the number of components the projection acted on.
///
/// Atomic: every rate constant (`R⁻¹ σ_i`, `R⁻¹ u_j σ_i`) and radial factor is checked before the first write,
/// against a quarter of the scalar's range, so that no rate, radial correction or symmetric sum can overflow and
/// no `∞ · 0` can arise from a rule that does not fire.
///
/// # Errors
/// [`crate::Error::Overflow`] naming the rate, with the parameters unchanged.
#[cfg_attr(not(feature = "std"), inline(always))]
#[cfg_attr(
    feature = "std",
    multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx512f+avx512vl"))
)]
#[cfg_attr(feature = "std", inline(always))] // The dispatcher, into the step's copy (see `controller::measured_step`).
pub(crate) fn update<T, N, P, K, L, M>(
    design: &Design<T, N, P, K, L, M>,
    theta: &mut Parameters<T, N, M>,
    signals: &Signals<'_, T, N>,
    radial: &mut OVector<T, N>,
    inside: &mut Inside<T, N>,
    dt: T,
) -> Result<usize>
where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    let d = design;
    check_rates(d, signals)?;
    if d.projection != Projection::Radial {
        return Ok(update_componentwise(d, theta, signals, inside, dt));
    }
    let n = d.subsystems();
    let m = d.rules();
    let b = d.bounds;
    let gains = &d.gains;
    let column = |i: usize| strength_column(d.shared, i);
    let (strengths, spreads) = (signals.strengths, signals.spreads);
    let mut projected = radial_factors(d, theta, signals, radial)?;
    // Radial steps are clamped to the widened box too (the continuous-time projection keeps θ near M; a
    // discrete step can overshoot).
    let (limit_c, limit_a, limit_w) = (
        b.centres + b.boundary_layer,
        b.spreads + b.boundary_layer,
        b.credits + b.boundary_layer,
    );

    // θc and θa, column by column over slices (no per-entry index checks, so the loops vectorise).
    let per_subsystem = signals
        .sigma
        .iter()
        .zip(radial.iter())
        .zip(gains.centres.iter().zip(gains.spreads.iter()));
    for (i, ((&sigma, &factor), (&gain_c, &gain_a))) in per_subsystem.enumerate() {
        // Column slices by range, not `chunks_exact`: its length division stays a panic path where the
        // zip is not inlined.
        let (Some(values), Some(spread_values)) = (
            theta.theta_c.as_mut_slice().get_mut(i * m..(i + 1) * m),
            theta.theta_a.as_mut_slice().get_mut(i * m..(i + 1) * m),
        ) else {
            continue;
        };
        let a = layer_column(strengths, m, column(i));
        let gain_c = centre_gain(gain_c);
        for (value, &aj) in values.iter_mut().zip(a) {
            let rate = gain_c * aj * sigma;
            projected += radial_step(value, rate - factor * *value, limit_c, dt);
        }
        if d.adapt_spreads {
            let s = layer_column(spreads, m, column(i));
            for (value, &sj) in spread_values.iter_mut().zip(s) {
                let rate = gain_a * sj * sigma;
                projected += radial_step(value, rate - factor * *value, limit_a, dt);
            }
        }
    }

    // Credits, column ω_ij by column, rate ((R⁻¹ a) u_j) σ_i, less the radial correction; in the symmetric
    // variant (39) the mean of the rates of ω_ij and ω_ji, written to both.
    let at = |v: &OVector<T, N>, i: usize| v.get(i).copied().unwrap_or_else(T::zero);
    let gain = |i: usize, j: usize| gains.credits.get((i, j)).copied().unwrap_or_else(T::zero);
    let (u, sigma) = (signals.u, signals.sigma);
    for i in 0..n {
        let first = if d.symmetric { i } else { 0 };
        for j in first..n {
            let a_i = layer_column(strengths, m, column(i));
            let (g_ij, u_j, s_i, f_i) = (gain(i, j), at(u, j), at(sigma, i), at(radial, i));
            let (own, mirrored) = (i * n + j, j * n + i);
            if !d.symmetric || i == j {
                let Some(values) = theta.omega.as_mut_slice().get_mut(own * m..(own + 1) * m) else {
                    continue;
                };
                for (value, &a) in values.iter_mut().zip(a_i) {
                    let rate = g_ij * a * u_j * s_i - f_i * *value;
                    projected += radial_step(value, rate, limit_w, dt);
                }
                continue;
            }
            // i < j: ω_ij lies before ω_ji.
            let Some((head, tail)) = theta.omega.as_mut_slice().split_at_mut_checked(mirrored * m) else {
                continue;
            };
            let (Some(values), Some(mirror)) = (head.get_mut(own * m..(own + 1) * m), tail.get_mut(..m)) else {
                continue;
            };
            let a_j = layer_column(strengths, m, column(j));
            let (g_ji, u_i, s_j, f_j) = (gain(j, i), at(u, i), at(sigma, j), at(radial, j));
            let half = T::lit(0.5);
            for (((value, &other), &a), &aj) in values.iter_mut().zip(mirror.iter()).zip(a_i).zip(a_j) {
                let rate = ((g_ij * a * u_j * s_i - f_i * *value) + (g_ji * aj * u_i * s_j - f_j * other)) * half;
                projected += radial_step(value, rate, limit_w, dt);
            }
            for (other, &value) in mirror.iter_mut().zip(values.iter()) {
                *other = value;
            }
        }
    }
    Ok(projected)
}

/// The component-wise form of [`update`]: each column of θc, θa and ω stepped by [`step_column`] (the pair
/// ω_ij, ω_ji of the symmetric variant by [`step_column_pair`]). A column's rates are a constant `k` times its
/// regressor `x_j` (a_j or s_j), so its Euler steps are taken as `(Δt k) x_j`: one multiplication a component
/// fewer than `Δt (k x_j)`, which the radial form keeps (its rates have a second term). Reads the gains, signals
/// and column bounds as slices indexed directly: nalgebra's iterators over the `n`-vectors and `n × n` matrices
/// kept the robot's step (1 280 components, five columns) at some 1 200 instructions of bookkeeping besides its
/// 1 800 of Euler steps.
#[inline(always)]
fn update_componentwise<T, N, P, K, L, M>(
    d: &Design<T, N, P, K, L, M>,
    theta: &mut Parameters<T, N, M>,
    signals: &Signals<'_, T, N>,
    inside: &mut Inside<T, N>,
    dt: T,
) -> usize
where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    let (n, m, b) = (d.subsystems(), d.rules(), d.bounds);
    let layer = b.boundary_layer;
    let gains = &d.gains;
    let (gain_c, gain_a, gain_w) = (
        gains.centres.as_slice(),
        gains.spreads.as_slice(),
        gains.credits.as_slice(),
    );
    let (sigma, u) = (signals.sigma.as_slice(), signals.u.as_slice());
    let column = |i: usize| layer_column(signals.strengths, m, strength_column(d.shared, i));
    let at = |v: &[T], k: usize| v.get(k).copied().unwrap_or_else(T::zero);
    let mut projected = 0;

    // Every column but the symmetric pairs through one instance of the column step, θc_i, then θa_i, then ω_ij
    // (c = 2n + i n + j): written as one loop over the columns rather than one per kind, so that the unrolled
    // copies of the column step do not each keep their set-up (for the robot some 200 instructions a step).
    // The gains and the bounds of ω are n × n column-major: entry (i, j) at j n + i; ω_ij is θ's column i n + j.
    let spread_bound = d.shape.spread_regressor_bound();
    let (top_c, top_a, top_w) = (
        inside.centres.as_mut_slice(),
        inside.spreads.as_mut_slice(),
        inside.credits.as_mut_slice(),
    );
    for c in 0..n * (n + 2) {
        // k is Δt times the rate constant, so k x_j is the component's step.
        let (values, x, k, step_bound, top, bound) = if c < n {
            let i = c;
            // A firing strength is at most 1, so |k a_j| ≤ |k|.
            let k = dt * (centre_gain(at(gain_c, i)) * at(sigma, i));
            let values = theta.theta_c.as_mut_slice().get_mut(i * m..(i + 1) * m);
            (values, column(i), k, k.abs(), top_c.get_mut(i), b.centres)
        } else if c < 2 * n {
            if !d.adapt_spreads {
                continue;
            }
            let i = c - n;
            // |k s_j| ≤ |k| s_max where the shape bounds its regressor (the paper's by 1/2); without a bound
            // (TYPE II and III, b < 1) the column always takes the projected form.
            let k = dt * (at(gain_a, i) * at(sigma, i));
            let step_bound = spread_bound.map_or_else(|| T::max_value().unwrap_or_else(T::one), |s| k.abs() * s);
            let s = layer_column(signals.spreads, m, strength_column(d.shared, i));
            let values = theta.theta_a.as_mut_slice().get_mut(i * m..(i + 1) * m);
            (values, s, k, step_bound, top_a.get_mut(i), b.spreads)
        } else {
            let own = c - 2 * n;
            let (i, j) = (own / n, own % n);
            if d.symmetric && i != j {
                continue;
            }
            let k = dt * (at(gain_w, j * n + i) * at(u, j) * at(sigma, i));
            let values = theta.omega.as_mut_slice().get_mut(own * m..(own + 1) * m);
            (values, column(i), k, k.abs(), top_w.get_mut(j * n + i), b.credits)
        };
        if let (Some(values), Some(top)) = (values, top) {
            let steps = x.iter().map(move |&xj| k * xj);
            projected += step_column(values, steps, step_bound, top, bound, layer);
        }
    }

    // The pairs (i, j), (j, i) of the symmetric variant (39): the mean of both rates, computed once and written
    // to both, so ω_ij = ω_ji bit for bit.
    if !d.symmetric {
        return projected;
    }
    let omega = theta.omega.as_mut_slice();
    let half = T::lit(0.5);
    for i in 0..n {
        let (a_i, s_i) = (column(i), at(sigma, i));
        for j in i + 1..n {
            let (own, mirrored) = (i * n + j, j * n + i);
            // ω_ij lies before ω_ji.
            let Some((head, tail)) = omega.split_at_mut_checked(mirrored * m) else {
                continue;
            };
            let (Some(values), Some(mirror)) = (head.get_mut(own * m..(own + 1) * m), tail.get_mut(..m)) else {
                continue;
            };
            let a_j = column(j);
            let (g_ij, u_j) = (at(gain_w, j * n + i), at(u, j));
            let (g_ji, u_i, s_j) = (at(gain_w, i * n + j), at(u, i), at(sigma, j));
            let (k_ij, k_ji) = (dt * (g_ij * u_j * s_i * half), dt * (g_ji * u_i * s_j * half));
            let steps = a_i.iter().zip(a_j).map(move |(&a, &aj)| k_ij * a + k_ji * aj);
            let step_bound = k_ij.abs() + k_ji.abs();
            if let Some(top) = top_w.get_mut(mirrored) {
                projected += step_column_pair(values, Some(mirror), steps, step_bound, top, b.credits, layer, COUNTS);
                let top = *top;
                if let Some(other) = top_w.get_mut(own) {
                    *other = top;
                }
            }
        }
    }
    projected
}

/// One Euler step of a radially projected component, clamped to the widened box; 1 if the clamp acted.
#[inline(always)]
fn radial_step<T: Real>(value: &mut T, rate: T, limit: T, dt: T) -> usize {
    let next = *value + dt * rate;
    *value = clamp_to_box(next, limit);
    usize::from(!next.is_finite() || next.abs() > limit)
}

/// A quarter of the scalar's range: the ceiling on every rate constant, so that a rate (at most the constant),
/// a radial correction (at most as large again) and the symmetric variant's sum of two stay finite.
fn rate_ceiling<T: Real>() -> T {
    T::max_value().unwrap_or_else(T::one) * T::lit(0.25)
}

/// Checks every rate constant of (34) against [`rate_ceiling`] before anything is written.
fn check_rates<T, N, P, K, L, M>(d: &Design<T, N, P, K, L, M>, signals: &Signals<'_, T, N>) -> Result<()>
where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    let ceiling = rate_ceiling::<T>();
    let within = |k: T| k.abs() <= ceiling;
    let gains = &d.gains;
    for (i, &sigma) in signals.sigma.iter().enumerate() {
        let (gain_c, gain_a) = (gains.centres.get(i).copied(), gains.spreads.get(i).copied());
        if !within(centre_gain(gain_c.unwrap_or_else(T::zero)) * sigma) {
            return Err(Error::Overflow("adaptation rate of theta_c (gain * sigma of (34))"));
        }
        if d.adapt_spreads && !within(gain_a.unwrap_or_else(T::zero) * sigma) {
            return Err(Error::Overflow("adaptation rate of theta_a (gain * sigma of (34))"));
        }
        for (j, &u) in signals.u.iter().enumerate() {
            let gain = gains.credits.get((i, j)).copied().unwrap_or_else(T::zero);
            if !within(gain * u * sigma) {
                return Err(Error::Overflow("adaptation rate of omega (gain * u * sigma of (34))"));
            }
        }
    }
    Ok(())
}

/// The radial factors `d_M θ_iᵀ θ̇_i / |θ_i|²` of (36)-(37) of every subsystem into `radial`; returns how many
/// subsystems are projected.
///
/// # Errors
/// [`crate::Error::Overflow`] for a factor whose correction `factor · θ` could overflow.
fn radial_factors<T, N, P, K, L, M>(
    d: &Design<T, N, P, K, L, M>,
    theta: &Parameters<T, N, M>,
    signals: &Signals<'_, T, N>,
    radial: &mut OVector<T, N>,
) -> Result<usize>
where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    let (n, m, b, gains) = (d.subsystems(), d.rules(), d.bounds, &d.gains);
    let largest = b.centres.max(b.spreads).max(b.credits) + b.boundary_layer;
    let ceiling = rate_ceiling::<T>();
    let mut projected = 0;
    for i in 0..n {
        let column = strength_column(d.shared, i);
        let a = layer_column(signals.strengths, m, column);
        let s = layer_column(signals.spreads, m, column);
        let sigma = signals.sigma[i];
        let (mut dot, mut norm, mut excess) = (T::zero(), T::zero(), T::zero());
        let mut add = |value: T, rate: T, bound: T| {
            dot += value * rate;
            norm += value * value;
            excess += box_excess_squared(value, bound);
        };
        for (k, &aj) in a.iter().enumerate() {
            add(
                theta.theta_c[(k, i)],
                centre_gain(gains.centres[i]) * aj * sigma,
                b.centres,
            );
            if d.adapt_spreads {
                let sj = s.get(k).copied().unwrap_or_else(T::zero);
                add(theta.theta_a[(k, i)], gains.spreads[i] * sj * sigma, b.spreads);
            }
            for j in 0..n {
                let rate = gains.credits[(i, j)] * aj * signals.u[j] * sigma;
                add(theta.omega[(k, i * n + j)], rate, b.credits);
            }
        }
        let factor = radial_factor(dot, norm, excess.sqrt(), b.boundary_layer);
        if !factor.is_finite() || factor.abs() * largest > ceiling {
            return Err(Error::Overflow("radial projection factor of (37)"));
        }
        radial[i] = factor;
        projected += usize::from(factor > T::zero());
    }
    Ok(projected)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deadzone_compares_the_sum_of_squares() {
        let dz = Deadzone::new(0.5).unwrap();
        assert!(dz.holds(&[0.3, 0.4]));
        assert!(!dz.holds(&[0.3, 0.41]));
        assert!(Deadzone::new(-1.0).is_err());
    }

    #[test]
    fn componentwise_step_never_leaves_the_widened_box() {
        let mut theta = [1.9_f64];
        let mut top = 1.9;
        for _ in 0..100 {
            step_column(&mut theta, [0.5].into_iter(), 0.5, &mut top, 2.0, 0.05);
            assert!(theta[0].abs() <= top);
        }
        assert!(theta[0] <= 2.05 && theta[0] > 2.0);
        // Inward motion is never slowed.
        let before = theta[0];
        let mut top = unknown_top();
        assert_eq!(
            step_column(&mut theta, [-0.01].into_iter(), 0.01, &mut top, 2.0, 0.05),
            0
        );
        assert_eq!(theta[0], before - 0.01);
    }

    #[test]
    fn the_once_per_column_test_changes_no_bit() {
        // Columns inside the box, some close to its edge, some below the slack level, with steps up to the bound,
        // stepped many times: the plain Euler steps (taken while `top` says the column is inside, with or without
        // a test of the components) and the projected form (forced by an unknown `top`) agree bit for bit, and
        // `top` stays a bound on every component. Both measures of the tested plain step: the hosts' counts and
        // the no_std targets' largest |θ_k|.
        let (bound, layer, dt) = (2.0, 0.05, 1e-3);
        for (seed, counts) in (0..200u32).flat_map(|seed| [(seed, true), (seed, false)]) {
            let value = |k: u32| f64::from((seed * 7919 + k * 104_729) % 2001) / 1000.0 - 1.0;
            let width = [1.0, 0.9, 0.5][seed as usize % 3];
            let start: Vec<f64> = (0..37).map(|k| width * bound * value(k)).collect();
            let k = dt * (40.0 * value(99));
            let steps: Vec<f64> = (0..37).map(|j| k * (0.5 + 0.5 * value(j + 50))).collect();
            let (mut plain, mut projected) = (start.clone(), start.clone());
            let mut top = start.iter().fold(0.0, |top: f64, v| top.max(v.abs()));
            for _ in 0..60 {
                let steps_now = steps.iter().copied();
                let counted = step_column_pair(&mut plain, None, steps_now, k.abs(), &mut top, bound, layer, counts);
                let mut forced = unknown_top();
                let expected = step_column(
                    &mut projected,
                    steps.iter().copied(),
                    k.abs(),
                    &mut forced,
                    bound,
                    layer,
                );
                assert_eq!(counted, expected);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&plain), bits(&projected));
                assert!(plain.iter().all(|v| v.abs() <= top));
                assert_eq!(forced <= bound, plain.iter().all(|v| v.abs() <= bound));
            }
        }
    }

    #[test]
    fn a_column_partly_outside_projects_only_its_components_outside() {
        // Columns with components beyond the bound (some in the boundary layer, some past it) and steps within
        // the bound: each path of `step_column` against the projected form component by component, bit for bit.
        let (bound, layer, dt) = (2.0, 0.05, 1e-3);
        let limit = bound + layer;
        for seed in 0..200u32 {
            let value = |k: u32| f64::from((seed * 7919 + k * 104_729) % 2001) / 1000.0 - 1.0;
            let start: Vec<f64> = (0..37).map(|k| (bound + 0.1) * value(k)).collect();
            let scale = if seed % 2 == 0 { 40.0 } else { 400.0 };
            let k = dt * (scale * value(99));
            let steps: Vec<f64> = (0..37).map(|j| k * (0.5 + 0.5 * value(j + 50))).collect();
            let mut found = start.clone();
            let mut top = start.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let counted = step_column(&mut found, steps.iter().copied(), k.abs(), &mut top, bound, layer);
            let mut expected = start.clone();
            let mut count = 0;
            for (v, &step) in expected.iter_mut().zip(&steps) {
                count += usize::from(step_componentwise(v, step, bound, 1.0 / layer, limit));
            }
            assert_eq!(found, expected);
            assert_eq!(counted, count);
            assert_eq!(top <= bound, expected.iter().all(|v| v.abs() <= bound));
            assert!(expected.iter().all(|v| v.abs() <= top));
            // The no_std targets' form, which tests only the ends of the components that were beyond the bound.
            let mut again = start.clone();
            let (counted, outside) = step_partly_outside(&mut again, steps.iter().copied(), bound, layer);
            if start.iter().any(|v| v.abs() > bound) && (bound + k.abs()) * (1.0 + 16.0 * f64::EPSILON) <= limit {
                assert_eq!(again, expected);
                assert_eq!(counted, count);
                let ends_outside = expected.iter().filter(|v| v.abs() > bound).count();
                assert_eq!(outside == 0, ends_outside == 0);
            }
        }
    }

    #[test]
    fn a_column_inside_the_box_is_only_clamped() {
        // Columns inside the box with steps that carry some components past M + ε* (no step bound claimed): the
        // clamped Euler step (taken when the column is known inside) and the projected form (forced by an
        // unknown `top`) agree bit for bit, in the values, the count and the columns inside after the step.
        let (bound, layer, dt) = (2.0, 0.05, 1e-3);
        let mut clamped_somewhere = false;
        for seed in 0..200u32 {
            let value = |k: u32| f64::from((seed * 7919 + k * 104_729) % 2001) / 1000.0 - 1.0;
            let start: Vec<f64> = (0..37).map(|k| bound * value(k)).collect();
            let steps: Vec<f64> = (0..37).map(|j| dt * (400.0 * value(j + 50))).collect();
            let (mut clamped, mut projected) = (start.clone(), start.clone());
            let (mut top_clamped, mut top_projected) = (start.iter().fold(0.0_f64, |m, v| m.max(v.abs())), f64::MAX);
            let unbounded = f64::MAX;
            let steps = || steps.iter().copied();
            let counted = step_column(&mut clamped, steps(), unbounded, &mut top_clamped, bound, layer);
            let expected = step_column(&mut projected, steps(), unbounded, &mut top_projected, bound, layer);
            assert_eq!(counted, expected);
            assert_eq!(clamped, projected);
            assert_eq!(top_clamped <= bound, top_projected <= bound);
            assert!(clamped.iter().all(|v| v.abs() <= top_clamped));
            clamped_somewhere |= counted > 0;
        }
        assert!(clamped_somewhere);
    }

    #[test]
    fn radial_factor_removes_the_outward_part() {
        // θ = (3, 0) outside a box of 2 by more than ε*: the outward rate (1, 1) loses its radial component.
        let theta: [f64; 2] = [3.0, 0.0];
        let rate: [f64; 2] = [1.0, 1.0];
        let dot = theta[0] * rate[0] + theta[1] * rate[1];
        let factor = radial_factor(dot, 9.0, 1.0, 0.05);
        let projected = [rate[0] - factor * theta[0], rate[1] - factor * theta[1]];
        assert!(projected[0].abs() < 1e-15 && (projected[1] - 1.0).abs() < 1e-15);
        assert_eq!(radial_factor(-1.0, 9.0, 1.0, 0.05), 0.0);
    }
}
