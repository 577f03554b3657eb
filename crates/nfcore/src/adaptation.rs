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

use crate::error::{Result, finite, positive};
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

/// One forward-Euler step of a component `θ` with rate `rate`, with the component-wise projection onto
/// `|θ| ≤ bound + ε*`. Returns whether the projection changed the step.
///
/// Written with selects rather than early exits so that [`step_all_componentwise`] vectorises; `1/ε*` and
/// `M + ε*` come computed once from the caller, a multiplication instead of a division per component.
#[inline(always)]
fn step_componentwise<T: Real>(theta: &mut T, rate: T, bound: T, inverse_layer: T, limit: T, dt: T) -> bool {
    let value = *theta;
    let excess = value.abs() - bound;
    // `&`, not `&&`: both tests are cheap, and a branch would stop the loops from vectorising.
    let outward = (excess > T::zero()) & (value * rate > T::zero());
    // min(excess/ε*, 1) as a select: the same value, but `min` does not vectorise on baseline x86-64.
    let depth = excess * inverse_layer;
    let depth = if depth < T::one() { depth } else { T::one() };
    let rate = if outward { rate * (T::one() - depth) } else { rate };
    let next = value + dt * rate;
    // `clamp` as two selects (the same result, NaN included).
    let low = if next < -limit { -limit } else { next };
    *theta = if low > limit { limit } else { low };
    outward | (next.abs() > limit)
}

/// [`step_componentwise`] for every component of `values` with the matching rate of `rates`; returns how many
/// the projection changed. One loop of selects, which vectorises.
#[inline(always)]
pub(crate) fn step_all_componentwise<T: Real>(
    values: &mut [T],
    rates: impl Iterator<Item = T>,
    bound: T,
    layer: T,
    dt: T,
) -> usize {
    let (inverse_layer, limit) = (T::one() / layer, bound + layer);
    values.iter_mut().zip(rates).fold(0, |projected, (value, rate)| {
        projected + usize::from(step_componentwise(value, rate, bound, inverse_layer, limit, dt))
    })
}

/// The distance from `θ` to the box `|θ_k| ≤ bound_k`, squared, accumulated component by component.
#[inline]
pub(crate) fn box_excess_squared<T: Real>(theta: T, bound: T) -> T {
    let excess = (theta.abs() - bound).max(T::zero());
    excess * excess
}

/// The radial factor `d_M θ_iᵀ θ̇_i / |θ_i|²` of (36)-(37): the update becomes `θ̇ − factor · θ`.
///
/// `dot` is `θ_iᵀ θ̇_i`, `norm_squared` is `|θ_i|²` and `distance` is `dist(θ_i, M_i)`.
#[inline]
pub(crate) fn radial_factor<T: Real>(dot: T, norm_squared: T, distance: T, layer: T) -> T {
    if dot <= T::zero() || norm_squared <= T::zero() || distance <= T::zero() {
        return T::zero();
    }
    (distance / layer).min(T::one()) * dot / norm_squared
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
        let mut theta = [1.9];
        for _ in 0..100 {
            step_all_componentwise(&mut theta, [50.0].into_iter(), 2.0, 0.05, 0.01);
        }
        assert!(theta[0] <= 2.05 && theta[0] > 2.0);
        // Inward motion is never slowed.
        let before = theta[0];
        assert_eq!(
            step_all_componentwise(&mut theta, [-1.0].into_iter(), 2.0, 0.05, 0.01),
            0
        );
        assert_eq!(theta[0], before - 0.01);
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
