//! The two-link planar robot of section 7.2, (58)-(60): the paper's MIMO example (n = 2, p = 2), with link 1
//! carrying a heavy link 2 (m2 / m1 = 12.7).
//!
//! ```text
//! M(q) q̈ + h(q, q̇) + τ_g(q) = u + d(q̇, t)                                                 (58)
//!
//! M11 = (m1 + m2) r1² + m2 r2² + 2 m2 r1 r2 c2 + J1
//! M12 = M21 = m2 r2² + m2 r1 r2 c2
//! M22 = m2 r2² + J2
//!
//! h1 = −m2 r1 r2 s2 (2 q̇1 q̇2 + q̇2²)            (docs/design.md §5: the printed vector is a typesetting error)
//! h2 =  m2 r1 r2 s2 q̇1²
//!
//! τ_g1 = ((m1 + m2) a1 c1 + m2 a2 c12) g      (docs/design.md §5: the printed c2 is c1)
//! τ_g2 = m2 a2 c12 g                          a_i = l_i as printed, or r_i ([`GravityArm`])
//!
//! d1 = 2.0 sin q̇1 + 2.5 sin q̇2 + 0.5 sin t                                                  (59)
//! d2 = 5.0 sin q̇1 + 4.0 sin q̇2 + 0.4 sin t
//!
//! c1 = cos q1, s2 = sin q2, c12 = cos(q1 + q2); angles in rad from the horizontal, torques in N·m
//! ```
//!
//! In the form (1) with `x = (q1, q̇1, q2, q̇2)`, `y = q`:
//!
//! ```text
//! f(x) = −M⁻¹ (h + τ_g),   G(x) = M⁻¹ (symmetric positive definite),   v(x, t) = M⁻¹ d
//! ```
//!
//! The inertia matrix is the Lagrangian of point masses m1 at `r1·e(q1)` and m2 at `r1·e(q1) + r2·e(q1 + q2)`
//! plus rotor inertias J1 (turning with q1) and J2 (turning with q2); `h` above is what the Euler-Lagrange
//! equations give for it, and with `u = 0`, `d = 0` the energy `½ q̇ᵀ M q̇ + V(q)` is conserved.
//!
//! The friction terms of (59) are `+k sin q̇`: they feed energy in (negative damping). docs/design.md §5 keeps them.

use nalgebra::{Matrix2, Vector2, Vector4};
use nfcore::{Real, Result};

use crate::checks::{coefficient, factor, gravity, physical};
use crate::perturb::{Perturb, Scaling};
use crate::plant::Plant;
use crate::reference::{Sinusoid, Sinusoids};

/// The lever arms of gravity in `τ_g`: which lengths multiply `c1` and `c12`.
///
/// Both choices make `τ_g` the gradient of a potential `V`, so energy conservation holds with either and cannot
/// tell them apart; they differ by a factor `l_i / r_i = 2` in the gravity torque.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GravityArm {
    /// `a_i = l_i`, as printed in (58) and as docs/design.md §5 decides: the textbook formula for masses at the link
    /// ends. The reproductions of the paper use this.
    #[default]
    LinkLength,
    /// `a_i = r_i`: the potential of the same point-mass model that gives the printed `M(q)` (masses at `r_i`),
    /// so that `M`, `h` and `τ_g` all come from one Lagrangian.
    MassRadius,
}

/// The two-link robot (58)-(59), state `x = (q1, q̇1, q2, q̇2)`, inputs the joint torques `u = (u1, u2)`.
///
/// `Default` is the paper's robot; [`nominal`](TwoLinkRobot::nominal) the nominal model of the least-squares
/// initialisation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoLinkRobot<T> {
    /// Length of link 1 `l1` in m (`> 0`).
    pub l1: T,
    /// Length of link 2 `l2` in m (`> 0`).
    pub l2: T,
    /// Mass radius of link 1 `r1` in m (`> 0`).
    pub r1: T,
    /// Mass radius of link 2 `r2` in m (`> 0`).
    pub r2: T,
    /// Inertia `J1` of joint 1 in kg·m² (`> 0`).
    pub j1: T,
    /// Inertia `J2` of joint 2 in kg·m² (`> 0`).
    pub j2: T,
    /// Mass of link 1 `m1` in kg (`> 0`).
    pub m1: T,
    /// Mass of link 2 and its load `m2` in kg (`> 0`).
    pub m2: T,
    /// Gravitational acceleration `g` in m/s² (`≥ 0`; 0 turns gravity off).
    pub g: T,
    /// Which lengths are the lever arms of gravity.
    pub gravity_arm: GravityArm,
    /// Friction coefficients of (59): `d_i += Σ_j friction[(i, j)] sin q̇_j`, in N·m.
    pub friction: Matrix2<T>,
    /// Amplitudes of the torque disturbance of (59): `d_i += disturbance_amplitude[i] sin t`, in N·m.
    pub disturbance_amplitude: Vector2<T>,
}

impl<T: Real> Default for TwoLinkRobot<T> {
    fn default() -> Self {
        let (l1, l2) = (T::lit(2.0), T::lit(1.6));
        Self {
            l1,
            l2,
            r1: l1 * T::lit(0.5),
            r2: l2 * T::lit(0.5),
            j1: T::lit(5.0),
            j2: T::lit(5.0),
            m1: T::lit(0.5),
            m2: T::lit(6.35),
            g: T::lit(9.8),
            gravity_arm: GravityArm::LinkLength,
            friction: Matrix2::new(T::lit(2.0), T::lit(2.5), T::lit(5.0), T::lit(4.0)),
            disturbance_amplitude: Vector2::new(T::lit(0.5), T::lit(0.4)),
        }
    }
}

impl<T: Real> TwoLinkRobot<T> {
    /// The nominal model of section 7.2: `J1 = 4.8`, `J2 = 5.1`, `m1 = 0.48`, `m2 = 6.30`, the rest as the plant.
    pub fn nominal() -> Self {
        Self {
            j1: T::lit(4.8),
            j2: T::lit(5.1),
            m1: T::lit(0.48),
            m2: T::lit(6.30),
            ..Self::default()
        }
    }

    /// The same robot with `g = 0`.
    #[must_use]
    pub fn without_gravity(self) -> Self {
        Self { g: T::zero(), ..self }
    }

    /// The same robot without the friction terms of (59).
    #[must_use]
    pub fn without_friction(self) -> Self {
        Self {
            friction: Matrix2::zeros(),
            ..self
        }
    }

    /// The same robot without the `sin t` torque disturbance of (59).
    #[must_use]
    pub fn without_disturbance(self) -> Self {
        Self {
            disturbance_amplitude: Vector2::zeros(),
            ..self
        }
    }

    /// The paper's initial state `q(0) = (−1.5, −1.2)`, `q̇(0) = 0`, as `(q1, q̇1, q2, q̇2)`.
    pub fn initial_state() -> Vector4<T> {
        Vector4::new(T::lit(-1.5), T::zero(), T::lit(-1.2), T::zero())
    }

    /// The paper's reference (60): `q1d = π/12 sin(0.5πt)`, `q2d = 2.5π/12 cos(0.5πt) + 2.5π/24 cos(0.25πt)`.
    pub fn reference() -> Sinusoids<T, 2, 2> {
        let pi = T::pi();
        let half_pi = pi * T::lit(0.5);
        Sinusoids::new([
            [Sinusoid::new(pi / T::lit(12.0), T::zero(), half_pi), Sinusoid::zero()],
            [
                Sinusoid::new(T::zero(), T::lit(2.5) * pi / T::lit(12.0), half_pi),
                Sinusoid::new(T::zero(), T::lit(2.5) * pi / T::lit(24.0), pi * T::lit(0.25)),
            ],
        ])
    }

    /// Checks the parameters against the ranges of [`crate::checks`], which keep (58)-(59) finite.
    ///
    /// # Errors
    /// [`nfcore::Error::NonPositive`] for a length, mass or inertia that is not strictly positive,
    /// [`nfcore::Error::OutOfRange`] for a parameter outside its range, [`nfcore::Error::NonFinite`] for a NaN
    /// or infinite parameter; each names the parameter.
    pub fn validate(&self) -> Result<()> {
        physical("l1", self.l1)?;
        physical("l2", self.l2)?;
        physical("r1", self.r1)?;
        physical("r2", self.r2)?;
        physical("j1", self.j1)?;
        physical("j2", self.j2)?;
        physical("m1", self.m1)?;
        physical("m2", self.m2)?;
        gravity("g", self.g)?;
        self.friction.iter().try_for_each(|&k| coefficient("friction", k))?;
        self.disturbance_amplitude
            .iter()
            .try_for_each(|&k| coefficient("disturbance_amplitude", k))
    }

    /// The joint angles `q = (q1, q2)` of a state.
    pub fn positions(x: &Vector4<T>) -> Vector2<T> {
        let [[q1, _, q2, _]] = x.data.0;
        Vector2::new(q1, q2)
    }

    /// The joint rates `q̇ = (q̇1, q̇2)` of a state.
    pub fn velocities(x: &Vector4<T>) -> Vector2<T> {
        let [[_, dq1, _, dq2]] = x.data.0;
        Vector2::new(dq1, dq2)
    }

    /// The inertia matrix `M(q)` of (58), symmetric positive definite for valid parameters.
    ///
    /// ```
    /// use nfplants::TwoLinkRobot;
    /// use nalgebra::Vector2;
    ///
    /// // Arm stretched out (q2 = 0): M11 = 6.85·1 + 6.35·0.64 + 2·6.35·0.8 + 5, M12 = 6.35·0.64 + 6.35·0.8.
    /// let m = TwoLinkRobot::<f64>::default().inertia(&Vector2::new(0.3, 0.0));
    /// assert!((m[(0, 0)] - 26.074).abs() < 1e-12);
    /// assert!((m[(0, 1)] - 9.144).abs() < 1e-12);
    /// assert!((m[(1, 1)] - 9.064).abs() < 1e-12);
    /// ```
    pub fn inertia(&self, q: &Vector2<T>) -> Matrix2<T> {
        let c2 = q.y.cos();
        let (m1, m2, r1, r2) = (self.m1, self.m2, self.r1, self.r2);
        let coupling = m2 * r1 * r2 * c2;
        let m22 = m2 * r2 * r2;
        let m11 = (m1 + m2) * r1 * r1 + m22 + coupling * T::lit(2.0) + self.j1;
        let m12 = m22 + coupling;
        Matrix2::new(m11, m12, m12, m22 + self.j2)
    }

    /// `G = M(q)⁻¹` in closed form: `[[M22, −M12], [−M12, M11]] / det M`.
    pub fn inertia_inverse(&self, q: &Vector2<T>) -> Matrix2<T> {
        let [[m11, m12], [_, m22]] = self.inertia(q).data.0;
        let det = m11 * m22 - m12 * m12;
        Matrix2::new(m22, -m12, -m12, m11) / det
    }

    /// The Coriolis and centrifugal torques `h(q, q̇)` (docs/design.md §5).
    pub fn coriolis(&self, q: &Vector2<T>, dq: &Vector2<T>) -> Vector2<T> {
        let b = self.m2 * self.r1 * self.r2 * q.y.sin();
        let (dq1, dq2) = (dq.x, dq.y);
        Vector2::new(-b * (T::lit(2.0) * dq1 * dq2 + dq2 * dq2), b * dq1 * dq1)
    }

    /// The lever arms `(a1, a2)` of gravity.
    fn gravity_arms(&self) -> (T, T) {
        match self.gravity_arm {
            GravityArm::LinkLength => (self.l1, self.l2),
            GravityArm::MassRadius => (self.r1, self.r2),
        }
    }

    /// The gravity torques `τ_g(q) = ∂V/∂q` (docs/design.md §5).
    pub fn gravity(&self, q: &Vector2<T>) -> Vector2<T> {
        let (a1, a2) = self.gravity_arms();
        let outer = self.m2 * a2 * (q.x + q.y).cos() * self.g;
        Vector2::new((self.m1 + self.m2) * a1 * q.x.cos() * self.g + outer, outer)
    }

    /// Friction and torque disturbance `d(q̇, t)` of (59).
    pub fn friction_disturbance(&self, t: T, dq: &Vector2<T>) -> Vector2<T> {
        self.friction * dq.map(|rate| rate.sin()) + self.disturbance_amplitude * t.sin()
    }

    /// The kinetic energy `½ q̇ᵀ M(q) q̇` in J.
    pub fn kinetic_energy(&self, x: &Vector4<T>) -> T {
        let dq = Self::velocities(x);
        dq.dot(&(self.inertia(&Self::positions(x)) * dq)) * T::lit(0.5)
    }

    /// The potential energy `V(q) = g ((m1 + m2) a1 sin q1 + m2 a2 sin(q1 + q2))` in J, zero with both links
    /// horizontal; `τ_g = ∂V/∂q`.
    pub fn potential_energy(&self, x: &Vector4<T>) -> T {
        let q = Self::positions(x);
        let (a1, a2) = self.gravity_arms();
        self.g * ((self.m1 + self.m2) * a1 * q.x.sin() + self.m2 * a2 * (q.x + q.y).sin())
    }

    /// The total energy `½ q̇ᵀ M q̇ + V(q)`, whose rate is the power `q̇ᵀ (u + d)` of the joint torques.
    pub fn energy(&self, x: &Vector4<T>) -> T {
        self.kinetic_energy(x) + self.potential_energy(x)
    }
}

impl<T: Real> Perturb<T> for TwoLinkRobot<T> {
    /// Masses scale `m1`, `m2`; lengths scale `l_i` and `r_i`; inertias scale `J_i`; friction scales the
    /// coefficients of (59).
    fn scaled(&self, scaling: &Scaling<T>) -> Result<Self> {
        scaling.validate()?;
        let (m, l, j) = (scaling.masses, scaling.lengths, scaling.inertias);
        let plant = Self {
            l1: self.l1 * l,
            l2: self.l2 * l,
            r1: self.r1 * l,
            r2: self.r2 * l,
            j1: self.j1 * j,
            j2: self.j2 * j,
            m1: self.m1 * m,
            m2: self.m2 * m,
            friction: self.friction * scaling.friction,
            ..*self
        };
        plant.validate()?;
        Ok(plant)
    }

    /// The mass `m2` of link 2 and its load times `factor`.
    fn with_payload(&self, payload: T) -> Result<Self> {
        factor("payload", payload)?;
        let plant = Self {
            m2: self.m2 * payload,
            ..*self
        };
        plant.validate()?;
        Ok(plant)
    }
}

impl<T: Real> Plant<T, 4, 2> for TwoLinkRobot<T> {
    const RELATIVE_DEGREE: usize = 2;

    fn validate(&self) -> Result<()> {
        TwoLinkRobot::validate(self)
    }

    /// (58)-(59): `q̈ = M⁻¹ (u + d − h − τ_g)`.
    fn derivative(&self, t: T, x: &Vector4<T>, u: &Vector2<T>) -> Vector4<T> {
        let (q, dq) = (Self::positions(x), Self::velocities(x));
        let torque = u + self.friction_disturbance(t, &dq) - self.coriolis(&q, &dq) - self.gravity(&q);
        let ddq = self.inertia_inverse(&q) * torque;
        Vector4::new(dq.x, ddq.x, dq.y, ddq.y)
    }

    /// `f(x) = −M⁻¹ (h + τ_g)`.
    fn drift(&self, x: &Vector4<T>) -> Vector2<T> {
        let (q, dq) = (Self::positions(x), Self::velocities(x));
        -(self.inertia_inverse(&q) * (self.coriolis(&q, &dq) + self.gravity(&q)))
    }

    /// `G(x) = M(q)⁻¹`.
    fn gain(&self, x: &Vector4<T>) -> Matrix2<T> {
        self.inertia_inverse(&Self::positions(x))
    }

    /// `v(x, t) = M⁻¹ d`: friction and disturbance as accelerations.
    fn disturbance(&self, t: T, x: &Vector4<T>) -> Vector2<T> {
        self.inertia_inverse(&Self::positions(x)) * self.friction_disturbance(t, &Self::velocities(x))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::Reference;
    use crate::rk4::rk4_step;
    use core::f64::consts::PI;
    use nfcore::Error;
    use proptest::prelude::*;

    /// Runs `plant` with `u = 0` from `x0` for `steps` RK4 steps of `dt` and returns the largest deviation of
    /// `energy` from its initial value, relative to `scale`.
    fn energy_drift(
        plant: &TwoLinkRobot<f64>,
        x0: Vector4<f64>,
        dt: f64,
        steps: u32,
        energy: impl Fn(&Vector4<f64>) -> f64,
        scale: f64,
    ) -> f64 {
        let mut x = x0;
        let e0 = energy(&x);
        let mut worst: f64 = 0.0;
        for k in 0..steps {
            rk4_step(plant, f64::from(k) * dt, &mut x, &Vector2::zeros(), dt);
            worst = worst.max((energy(&x) - e0).abs() / scale);
        }
        worst
    }

    #[test]
    fn kinetic_energy_is_conserved_without_gravity_friction_and_input() {
        // 10 s at 1 ms from a fast spin (q̇ up to 3 rad/s): RK4 keeps ½ q̇ᵀ M q̇ to a relative 2e-13 (1e-11 asserted).
        let plant = TwoLinkRobot::<f64>::default()
            .without_gravity()
            .without_friction()
            .without_disturbance();
        let x0 = Vector4::new(-1.5, 2.0, -1.2, -3.0);
        let ke0 = plant.kinetic_energy(&x0);
        let drift = energy_drift(&plant, x0, 1e-3, 10_000, |x| plant.kinetic_energy(x), ke0);
        assert!(drift < 1e-11, "relative kinetic energy drift {drift:e}");
        // The motion is not trivial: the elbow angle changes and kinetic energy moves between the joints.
        let mut x = x0;
        for k in 0..1000 {
            rk4_step(&plant, f64::from(k) * 1e-3, &mut x, &Vector2::zeros(), 1e-3);
        }
        assert!((x[2] - x0[2]).abs() > 0.5);
    }

    #[test]
    fn total_energy_is_conserved_with_gravity_for_both_lever_arms() {
        // The robot swings through about 2 rad under gravity; drift relative to the potential energy's range
        // 2 g ((m1 + m2) a1 + m2 a2): 2e-13 measured, 1e-11 asserted.
        for arm in [GravityArm::LinkLength, GravityArm::MassRadius] {
            let plant = TwoLinkRobot::<f64> {
                gravity_arm: arm,
                ..Default::default()
            }
            .without_friction()
            .without_disturbance();
            let (a1, a2) = plant.gravity_arms();
            let scale = 2.0 * 9.8 * (6.85 * a1 + 6.35 * a2);
            let x0 = Vector4::new(-1.5, 0.5, -1.2, 0.0);
            let drift = energy_drift(&plant, x0, 1e-3, 10_000, |x| plant.energy(x), scale);
            assert!(drift < 1e-11, "{arm:?}: relative energy drift {drift:e}");
        }
    }

    #[test]
    fn the_printed_coriolis_vector_violates_the_power_balance() {
        // (58) as printed: h = (−b q̇1 (q̇1 + q̇2), b q̇2²). With u = d = 0 and no gravity, dE/dt = −q̇ᵀ(h − ½ Ṁ q̇)
        // must vanish; it does for the corrected h and not for the printed one, which is why docs/design.md §5
        // replaces it.
        let plant = TwoLinkRobot::<f64>::default();
        let (q, dq) = (Vector2::new(0.3_f64, 0.9), Vector2::new(1.0_f64, -2.0));
        let b = 6.35 * 1.0 * 0.8 * q.y.sin();
        let half_mdot_dq = Vector2::new(-b * dq.y * (2.0 * dq.x + dq.y), -b * dq.y * dq.x) * 0.5;
        let printed = Vector2::new(-b * dq.x * (dq.x + dq.y), b * dq.y * dq.y);
        assert!(dq.dot(&(plant.coriolis(&q, &dq) - half_mdot_dq)).abs() < 1e-12);
        assert!(dq.dot(&(printed - half_mdot_dq)).abs() > 1.0);
    }

    #[test]
    fn coriolis_follows_from_the_inertia_matrix_by_euler_lagrange() {
        // h = Ṁ q̇ − ½ ∂(q̇ᵀ M q̇)/∂q, with the derivatives of M(q) by central differences (error ≈ 1e-9).
        let plant = TwoLinkRobot::<f64>::default();
        let eps = 1e-5;
        for k in 0..40 {
            let s = f64::from(k);
            let q = Vector2::new((0.7 * s).sin() * 3.0, (1.3 * s).cos() * 3.0);
            let dq = Vector2::new((0.4 * s).cos() * 2.0, (0.9 * s).sin() * 2.0);
            let dm = |axis: usize| {
                let e = Vector2::ith(axis, eps);
                (plant.inertia(&(q + e)) - plant.inertia(&(q - e))) / (2.0 * eps)
            };
            let mdot = dm(0) * dq.x + dm(1) * dq.y;
            let gradient = Vector2::new(dq.dot(&(dm(0) * dq)), dq.dot(&(dm(1) * dq)));
            let lagrange = mdot * dq - gradient * 0.5;
            let h = plant.coriolis(&q, &dq);
            assert!((h - lagrange).amax() < 1e-8, "q = {q}, q̇ = {dq}: {h} vs {lagrange}");
        }
    }

    #[test]
    fn gravity_is_the_gradient_of_the_potential_energy() {
        for arm in [GravityArm::LinkLength, GravityArm::MassRadius] {
            let plant = TwoLinkRobot::<f64> {
                gravity_arm: arm,
                ..Default::default()
            };
            let eps = 1e-6;
            for k in 0..40 {
                let s = f64::from(k);
                let x = Vector4::new((0.7 * s).sin() * 3.0, 0.0, (1.1 * s).cos() * 3.0, 0.0);
                let numeric = Vector2::new(
                    (plant.potential_energy(&(x + Vector4::x() * eps))
                        - plant.potential_energy(&(x - Vector4::x() * eps)))
                        / (2.0 * eps),
                    (plant.potential_energy(&(x + Vector4::z() * eps))
                        - plant.potential_energy(&(x - Vector4::z() * eps)))
                        / (2.0 * eps),
                );
                let exact = plant.gravity(&TwoLinkRobot::positions(&x));
                assert!((numeric - exact).amax() < 1e-6 * exact.amax().max(1.0), "{arm:?}");
            }
        }
    }

    #[test]
    fn mass_radius_arms_halve_the_gravity_torque() {
        let printed = TwoLinkRobot::<f64>::default();
        let consistent = TwoLinkRobot::<f64> {
            gravity_arm: GravityArm::MassRadius,
            ..Default::default()
        };
        let q = Vector2::new(0.0, 0.0);
        // Both links horizontal: τ_g1 = ((m1 + m2) l1 + m2 l2) g = (6.85·2 + 6.35·1.6)·9.8.
        assert!((printed.gravity(&q).x - 233.828).abs() < 1e-9);
        assert!((printed.gravity(&q) - consistent.gravity(&q) * 2.0).amax() < 1e-12);
    }

    proptest! {
        #[test]
        fn inertia_is_symmetric_positive_definite_and_g_is_its_inverse(q1 in -10.0..10.0f64, q2 in -10.0..10.0f64) {
            for plant in [TwoLinkRobot::<f64>::default(), TwoLinkRobot::nominal()] {
                let q = Vector2::new(q1, q2);
                let m = plant.inertia(&q);
                prop_assert_eq!(m[(0, 1)], m[(1, 0)]);
                // Sylvester: leading minors positive. det M ≥ J1 J2 = 25 or so, far from zero.
                prop_assert!(m[(0, 0)] > 0.0);
                prop_assert!(m.determinant() > 20.0);
                let x = Vector4::new(q1, 0.3, q2, -0.2);
                let identity = plant.gain(&x) * m;
                prop_assert!((identity - Matrix2::identity()).amax() < 1e-14);
                prop_assert_eq!(plant.gain(&x), plant.gain(&x).transpose());
            }
        }

        #[test]
        fn affine_form_equals_the_derivative(
            t in -10.0..10.0f64,
            x in proptest::array::uniform4(-5.0..5.0f64),
            u in proptest::array::uniform2(-200.0..200.0f64),
        ) {
            let plant = TwoLinkRobot::<f64>::default();
            let x = Vector4::from(x);
            let u = Vector2::from(u);
            let dx = plant.derivative(t, &x, &u);
            let affine = plant.highest_derivative(t, &x, &u);
            let scale = 1.0 + dx.amax();
            prop_assert!((Vector2::new(dx[1], dx[3]) - affine).amax() < 1e-12 * scale);
            prop_assert_eq!(Vector2::new(dx[0], dx[2]), TwoLinkRobot::velocities(&x));
            prop_assert_eq!(plant.output(&x), TwoLinkRobot::positions(&x));
        }

        #[test]
        fn energy_rate_is_the_power_of_the_torques(
            t in -10.0..10.0f64,
            x in proptest::array::uniform4(-3.0..3.0f64),
            u in proptest::array::uniform2(-100.0..100.0f64),
        ) {
            // dE/dt along ẋ, by a central difference in the direction ẋ, equals q̇ᵀ (u + d).
            let plant = TwoLinkRobot::<f64>::default();
            let x = Vector4::from(x);
            let u = Vector2::from(u);
            let dx = plant.derivative(t, &x, &u);
            let eps = 1e-6;
            let rate = (plant.energy(&(x + dx * eps)) - plant.energy(&(x - dx * eps))) / (2.0 * eps);
            let dq = TwoLinkRobot::velocities(&x);
            let power = dq.dot(&(u + plant.friction_disturbance(t, &dq)));
            prop_assert!((rate - power).abs() < 1e-5 * (1.0 + power.abs() + dx.amax()), "{} vs {}", rate, power);
        }
    }

    #[test]
    fn paper_setup() {
        let plant = TwoLinkRobot::<f64>::default();
        assert_eq!(plant.validate(), Ok(()));
        assert_eq!(TwoLinkRobot::<f64>::nominal().validate(), Ok(()));
        assert_eq!((plant.r1, plant.r2), (1.0, 0.8));
        assert_eq!(TwoLinkRobot::<f64>::initial_state(), Vector4::new(-1.5, 0.0, -1.2, 0.0));
        let reference = TwoLinkRobot::<f64>::reference();
        let t: f64 = 1.7;
        let q1d = PI / 12.0 * (0.5 * PI * t).sin();
        let q2d = 2.5 * PI / 12.0 * (0.5 * PI * t).cos() + 2.5 * PI / 24.0 * (0.25 * PI * t).cos();
        let qd = reference.derivative(0, t);
        assert!((qd.x - q1d).abs() < 1e-15 && (qd.y - q2d).abs() < 1e-15);
        let ddq2d = -2.5 * PI / 12.0 * (0.5 * PI).powi(2) * (0.5 * PI * t).cos()
            - 2.5 * PI / 24.0 * (0.25 * PI).powi(2) * (0.25 * PI * t).cos();
        assert!((reference.derivative(2, t).y - ddq2d).abs() < 1e-14);
        // (59) at q̇ = (π/2, 0), t = π/2: d = (2.0 + 0.5, 5.0 + 0.4).
        let d = plant.friction_disturbance(PI / 2.0, &Vector2::new(PI / 2.0, 0.0));
        assert!((d - Vector2::new(2.5, 5.4)).amax() < 1e-14);
    }

    #[test]
    fn reference_derivatives_match_central_differences() {
        let reference = TwoLinkRobot::<f64>::reference();
        let h = 1e-4;
        for order in 0..3 {
            for k in 0..80 {
                let t = 0.1 * f64::from(k);
                let numeric = (reference.derivative(order, t + h) - reference.derivative(order, t - h)) / (2.0 * h);
                // Truncation h²/6 |q^(order+3)| ≤ h²/6 · 1.24 · (π/2)^(order+3) (1.24 = the sum of the
                // amplitudes), rounding ≈ 1e-16/h; a factor 2 of margin.
                let bound = 2.0 * (h * h / 6.0 * 1.24 * (PI / 2.0).powi(order as i32 + 3) + 1e-12);
                let error = (numeric - reference.derivative(order + 1, t)).amax();
                assert!(error < bound, "order {order} at t = {t}: {error:e} ≥ {bound:e}");
            }
        }
    }

    #[test]
    fn switches_remove_their_terms() {
        let plant = TwoLinkRobot::<f64>::default();
        let q = Vector2::new(0.4, -0.3);
        let dq = Vector2::new(1.2, -0.7);
        assert_eq!(plant.without_gravity().gravity(&q), Vector2::zeros());
        assert_eq!(
            plant
                .without_gravity()
                .potential_energy(&Vector4::new(0.4, 0.0, -0.3, 0.0)),
            0.0
        );
        let friction_only = plant.without_disturbance().friction_disturbance(0.9, &dq);
        assert_eq!(friction_only, plant.friction * dq.map(f64::sin));
        let disturbance_only = plant.without_friction().friction_disturbance(0.9, &dq);
        assert_eq!(disturbance_only, Vector2::new(0.5, 0.4) * 0.9f64.sin());
        let silent = plant.without_friction().without_disturbance();
        assert_eq!(silent.friction_disturbance(0.9, &dq), Vector2::zeros());
    }

    #[test]
    fn nominal_differs_only_in_inertias_and_masses() {
        let (plant, nominal) = (TwoLinkRobot::<f64>::default(), TwoLinkRobot::<f64>::nominal());
        assert_eq!((nominal.j1, nominal.j2, nominal.m1, nominal.m2), (4.8, 5.1, 0.48, 6.30));
        assert_eq!(
            (nominal.l1, nominal.l2, nominal.r1, nominal.r2, nominal.g),
            (2.0, 1.6, 1.0, 0.8, 9.8)
        );
        assert_ne!(plant.gain(&Vector4::zeros()), nominal.gain(&Vector4::zeros()));
    }

    #[test]
    fn validation_names_the_parameter() {
        let bad = TwoLinkRobot::<f64> {
            j2: -5.0,
            ..Default::default()
        };
        assert_eq!(bad.validate(), Err(Error::NonPositive("j2")));
        let bad = TwoLinkRobot::<f64> {
            g: -9.8,
            ..Default::default()
        };
        assert!(matches!(bad.validate(), Err(Error::OutOfRange { name: "g", .. })));
        let bad = TwoLinkRobot::<f64> {
            friction: Matrix2::new(1.0, f64::INFINITY, 0.0, 0.0),
            ..Default::default()
        };
        assert_eq!(bad.validate(), Err(Error::NonFinite("friction")));
        let bad = TwoLinkRobot::<f64> {
            m2: 1e308,
            ..Default::default()
        };
        assert!(matches!(bad.validate(), Err(Error::OutOfRange { name: "m2", .. })));
    }

    #[test]
    fn perturbations_scale_their_parameters() {
        let plant = TwoLinkRobot::<f64>::default();
        let s = Scaling {
            masses: 2.0,
            lengths: 0.5,
            inertias: 3.0,
            friction: 0.0 + 1e-3,
        };
        let scaled = plant.scaled(&s).unwrap();
        assert_eq!((scaled.m1, scaled.m2, scaled.l1, scaled.r2), (1.0, 12.7, 1.0, 0.4));
        assert_eq!((scaled.j1, scaled.j2), (15.0, 15.0));
        assert_eq!(scaled.friction, plant.friction * 1e-3);
        let loaded = plant.with_payload(3.0).unwrap();
        assert_eq!(
            loaded,
            TwoLinkRobot {
                m2: 6.35 * 3.0,
                ..plant
            }
        );
        assert!(matches!(
            plant.scaled(&Scaling {
                masses: 1e4,
                ..Default::default()
            }),
            Err(Error::OutOfRange { name: "masses", .. })
        ));
    }

    /// Computed-torque-free PD with gravity compensation along (60), to keep a run bounded for comparisons.
    fn pd<T: Real>(plant: &TwoLinkRobot<T>, t: T, x: &Vector4<T>) -> Vector2<T> {
        let reference = TwoLinkRobot::<T>::reference();
        let (q, dq) = (TwoLinkRobot::positions(x), TwoLinkRobot::velocities(x));
        let (qd, dqd) = (reference.derivative(0, t), reference.derivative(1, t));
        plant.gravity(&q) - (q - qd) * T::lit(400.0) - (dq - dqd) * T::lit(80.0)
    }

    #[test]
    fn f32_and_f64_agree_over_a_short_simulation() {
        // 2 s at 1 ms from the paper's initial state, full plant with friction and disturbance.
        let (p64, p32) = (TwoLinkRobot::<f64>::default(), TwoLinkRobot::<f32>::default());
        let (mut x64, mut x32) = (
            TwoLinkRobot::<f64>::initial_state(),
            TwoLinkRobot::<f32>::initial_state(),
        );
        for k in 0..2000 {
            let (t64, t32) = (f64::from(k) * 1e-3, k as f32 * 1e-3);
            let (u64, u32) = (pd(&p64, t64, &x64), pd(&p32, t32, &x32));
            rk4_step(&p64, t64, &mut x64, &u64, 1e-3);
            rk4_step(&p32, t32, &mut x32, &u32, 1e-3);
        }
        // Tracking has started (the error shrank from 1.5 rad) and both precisions agree to f32 accuracy.
        let qd = TwoLinkRobot::<f64>::reference().derivative(0, 2.0);
        assert!((TwoLinkRobot::positions(&x64) - qd).amax() < 0.2);
        for (a, b) in x64.iter().zip(x32.iter()) {
            assert!((a - f64::from(*b)).abs() < 1e-4 * (1.0 + a.abs()), "{a} vs {b}");
        }
    }
}
