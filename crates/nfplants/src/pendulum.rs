//! The inverted pendulum on a cart of section 7.1, (57): the paper's SISO example (n = 1, p = 2).
//!
//! ```text
//! ẋ1 = x2
//! ẋ2 = f(x) + g(x) u + v                                                                   (57)
//!
//!          g sin x1 − m l x2² cos x1 sin x1 / (m_c + m)              cos x1 / (m_c + m)
//! f(x) = ------------------------------------------- ,   g(x) = ------------------------------
//!             l (4/3 − m cos² x1 / (m_c + m))                     l (4/3 − m cos² x1 / (m_c + m))
//!
//! y = x1 = θ (rad, from upright),  x2 = θ̇ (rad/s),  u = force on the cart (N),  v = 0.5 sin t (rad/s²)
//! ```
//!
//! The paper gives no masses; docs/design.md §5 takes the standard g = 9.8 m/s², m_c = 1 kg, m = 0.1 kg and the
//! half-length l = 0.5 m. The denominator is at least l/3 > 0 for every angle, so the model has no singularity;
//! the gain g(x) vanishes with the pole horizontal (|x1| = π/2), where the cart cannot act on it.

use nalgebra::{SMatrix, SVector, Vector1, Vector2};
use nfcore::{Real, Result};

use crate::checks::{coefficient, factor, gravity, physical};
use crate::perturb::{Perturb, Scaling};
use crate::plant::Plant;
use crate::reference::{Sinusoid, Sinusoids};

/// The inverted pendulum (57), state `x = (θ, θ̇)`, input the force `u` on the cart.
///
/// `Default` is the paper's setup (docs/design.md §5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InvertedPendulum<T> {
    /// Gravitational acceleration `g` in m/s² (`[0, 1e3]`).
    pub g: T,
    /// Mass of the cart `m_c` in kg (`[1e-6, 1e6]`).
    pub cart_mass: T,
    /// Mass of the pole `m` in kg (`[1e-6, 1e6]`).
    pub pole_mass: T,
    /// Half-length of the pole `l` in m (`[1e-6, 1e6]`).
    pub half_length: T,
    /// Amplitude of the disturbance `v = amplitude · sin t` in rad/s² (`|·| ≤ 1e6`; 0 disables it).
    pub disturbance_amplitude: T,
}

impl<T: Real> Default for InvertedPendulum<T> {
    fn default() -> Self {
        Self {
            g: T::lit(9.8),
            cart_mass: T::lit(1.0),
            pole_mass: T::lit(0.1),
            half_length: T::lit(0.5),
            disturbance_amplitude: T::lit(0.5),
        }
    }
}

impl<T: Real> InvertedPendulum<T> {
    /// The paper's initial state `x(0) = (−π/60, 0)`.
    pub fn initial_state() -> Vector2<T> {
        Vector2::new(-T::pi() / T::lit(60.0), T::zero())
    }

    /// The paper's reference `y_d = π/15 sin t + π/30 cos t`.
    pub fn reference() -> Sinusoids<T, 1, 1> {
        Sinusoids::new([[Sinusoid::new(T::pi() / T::lit(15.0), T::pi() / T::lit(30.0), T::one())]])
    }

    /// Checks the parameters against the ranges of [`crate::checks`], which keep (57) finite.
    ///
    /// # Errors
    /// [`nfcore::Error::NonPositive`] for a mass or length that is not strictly positive,
    /// [`nfcore::Error::OutOfRange`] for a parameter outside its range, [`nfcore::Error::NonFinite`] for a NaN
    /// or infinite parameter; each names the parameter.
    pub fn validate(&self) -> Result<()> {
        gravity("g", self.g)?;
        physical("cart_mass", self.cart_mass)?;
        physical("pole_mass", self.pole_mass)?;
        physical("half_length", self.half_length)?;
        coefficient("disturbance_amplitude", self.disturbance_amplitude)
    }

    /// `(f(x), g(x))` of (57) for the angle `x1` and rate `x2`, sharing the trigonometry and the denominator.
    fn drift_and_gain(&self, x1: T, x2: T) -> (T, T) {
        let (s, c) = x1.sin_cos();
        let total = self.cart_mass + self.pole_mass;
        let l = self.half_length;
        let denominator = l * (T::lit(4.0 / 3.0) - self.pole_mass * c * c / total);
        let drift = (self.g * s - self.pole_mass * l * x2 * x2 * c * s / total) / denominator;
        let gain = c / total / denominator;
        (drift, gain)
    }
}

impl<T: Real> Perturb<T> for InvertedPendulum<T> {
    /// Masses scale `m_c` and `m`, lengths scale `l`; (57) has no separate inertia or friction, so those
    /// factors must be 1.
    fn scaled(&self, scaling: &Scaling<T>) -> Result<Self> {
        scaling.validate()?;
        Scaling::unit("inertias", scaling.inertias)?;
        Scaling::unit("friction", scaling.friction)?;
        let plant = Self {
            cart_mass: self.cart_mass * scaling.masses,
            pole_mass: self.pole_mass * scaling.masses,
            half_length: self.half_length * scaling.lengths,
            ..*self
        };
        plant.validate()?;
        Ok(plant)
    }

    /// The pole mass `m` times `factor`.
    fn with_payload(&self, payload: T) -> Result<Self> {
        factor("payload", payload)?;
        let plant = Self {
            pole_mass: self.pole_mass * payload,
            ..*self
        };
        plant.validate()?;
        Ok(plant)
    }
}

impl<T: Real> Plant<T, 2, 1> for InvertedPendulum<T> {
    const RELATIVE_DEGREE: usize = 2;

    fn validate(&self) -> Result<()> {
        InvertedPendulum::validate(self)
    }

    /// (57): `ẋ = (x2, f(x) + g(x) u + v(t))`.
    fn derivative(&self, t: T, x: &Vector2<T>, u: &Vector1<T>) -> Vector2<T> {
        let [[x1, x2]] = x.data.0;
        let [[force]] = u.data.0;
        let (drift, gain) = self.drift_and_gain(x1, x2);
        Vector2::new(x2, drift + gain * force + self.disturbance_amplitude * t.sin())
    }

    fn drift(&self, x: &Vector2<T>) -> Vector1<T> {
        let [[x1, x2]] = x.data.0;
        Vector1::new(self.drift_and_gain(x1, x2).0)
    }

    fn gain(&self, x: &Vector2<T>) -> SMatrix<T, 1, 1> {
        let [[x1, x2]] = x.data.0;
        SMatrix::<T, 1, 1>::new(self.drift_and_gain(x1, x2).1)
    }

    /// `v = amplitude · sin t`, independent of the state.
    fn disturbance(&self, t: T, _x: &SVector<T, 2>) -> Vector1<T> {
        Vector1::new(self.disturbance_amplitude * t.sin())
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

    /// (57) typed in again from the paper with the docs/design.md §5 constants, independently of the implementation.
    fn transcription(t: f64, x1: f64, x2: f64, u: f64) -> [f64; 2] {
        let (g, mc, m, l) = (9.8, 1.0, 0.1, 0.5);
        let den = l * (4.0 / 3.0 - m * x1.cos().powi(2) / (mc + m));
        let x2dot = (g * x1.sin() - m * l * x2 * x2 * x1.cos() * x1.sin() / (mc + m)) / den
            + (x1.cos() / (mc + m)) / den * u
            + 0.5 * t.sin();
        [x2, x2dot]
    }

    proptest! {
        #[test]
        fn derivative_matches_a_direct_transcription_of_57(
            t in -10.0..10.0f64, x1 in -3.2..3.2f64, x2 in -10.0..10.0f64, u in -50.0..50.0f64,
        ) {
            let plant = InvertedPendulum::<f64>::default();
            let dx = plant.derivative(t, &Vector2::new(x1, x2), &Vector1::new(u));
            let [a, b] = transcription(t, x1, x2, u);
            prop_assert_eq!(dx[0], a);
            prop_assert!((dx[1] - b).abs() <= 1e-12 * (1.0 + b.abs()), "{} vs {}", dx[1], b);
        }

        #[test]
        fn affine_form_equals_the_derivative(
            t in -10.0..10.0f64, x1 in -3.2..3.2f64, x2 in -10.0..10.0f64, u in -50.0..50.0f64,
        ) {
            let plant = InvertedPendulum::<f64>::default();
            let x = Vector2::new(x1, x2);
            let u = Vector1::new(u);
            let dx = plant.derivative(t, &x, &u);
            let affine = plant.highest_derivative(t, &x, &u);
            prop_assert!((dx[1] - affine[0]).abs() <= 1e-12 * (1.0 + dx[1].abs()));
            prop_assert_eq!(plant.output(&x)[0], x1);
        }
    }

    #[test]
    fn paper_setup() {
        let plant = InvertedPendulum::<f64>::default();
        assert_eq!(plant.validate(), Ok(()));
        assert_eq!(InvertedPendulum::<f64>::initial_state(), Vector2::new(-PI / 60.0, 0.0));
        let reference = InvertedPendulum::<f64>::reference();
        let t: f64 = 0.8;
        let expected = PI / 15.0 * t.sin() + PI / 30.0 * t.cos();
        assert!((reference.derivative(0, t)[0] - expected).abs() < 1e-15);
        // |v| ≤ 0.5 as the paper states, reached at t = π/2.
        assert!((plant.disturbance(PI / 2.0, &Vector2::zeros())[0] - 0.5).abs() < 1e-15);
    }

    #[test]
    fn zero_amplitude_disables_the_disturbance() {
        let plant = InvertedPendulum::<f64> {
            disturbance_amplitude: 0.0,
            ..Default::default()
        };
        let x = Vector2::new(0.0, 0.0);
        assert_eq!(plant.derivative(1.3, &x, &Vector1::new(0.0)), Vector2::zeros());
    }

    #[test]
    fn validation_names_the_parameter() {
        let plant = InvertedPendulum::<f64> {
            pole_mass: 0.0,
            ..Default::default()
        };
        assert_eq!(plant.validate(), Err(Error::NonPositive("pole_mass")));
        let plant = InvertedPendulum::<f64> {
            g: -1.0,
            ..Default::default()
        };
        assert!(matches!(plant.validate(), Err(Error::OutOfRange { name: "g", .. })));
        let plant = InvertedPendulum::<f64> {
            disturbance_amplitude: f64::NAN,
            ..Default::default()
        };
        assert_eq!(plant.validate(), Err(Error::NonFinite("disturbance_amplitude")));
        // Positive but so small or so large that (57) would overflow.
        for (plant, name) in [
            (
                InvertedPendulum::<f64> {
                    half_length: 5e-324,
                    ..Default::default()
                },
                "half_length",
            ),
            (
                InvertedPendulum::<f64> {
                    pole_mass: 1e308,
                    ..Default::default()
                },
                "pole_mass",
            ),
            (
                InvertedPendulum::<f64> {
                    g: 1e300,
                    ..Default::default()
                },
                "g",
            ),
        ] {
            assert!(
                matches!(plant.validate(), Err(Error::OutOfRange { name: n, .. }) if n == name),
                "{name}"
            );
        }
    }

    #[test]
    fn perturbations_scale_their_parameters() {
        let plant = InvertedPendulum::<f64>::default();
        let scaled = plant
            .scaled(&Scaling {
                masses: 2.0,
                lengths: 0.5,
                ..Default::default()
            })
            .unwrap();
        assert_eq!(
            (scaled.cart_mass, scaled.pole_mass, scaled.half_length),
            (2.0, 0.2, 0.25)
        );
        assert_eq!(plant.with_payload(3.0).unwrap().pole_mass, 0.1 * 3.0);
        assert!(matches!(
            plant.scaled(&Scaling {
                friction: 2.0,
                ..Default::default()
            }),
            Err(Error::OutOfRange { name: "friction", .. })
        ));
        assert!(matches!(
            plant.with_payload(0.0),
            Err(Error::OutOfRange { name: "payload", .. })
        ));
        assert_eq!(plant.with_payload(f64::NAN), Err(Error::NonFinite("payload")));
    }

    #[test]
    fn small_angle_linearisation_is_unstable_with_the_expected_pole() {
        // Near upright, θ̈ ≈ g θ / (l (4/3 − m/(m_c + m))): the open-loop pole is sqrt of that coefficient.
        let plant = InvertedPendulum::<f64> {
            disturbance_amplitude: 0.0,
            ..Default::default()
        };
        let theta = 1e-6;
        let a = plant.derivative(0.0, &Vector2::new(theta, 0.0), &Vector1::new(0.0))[1] / theta;
        let expected = 9.8 / (0.5 * (4.0 / 3.0 - 0.1 / 1.1));
        assert!((a - expected).abs() < 1e-9 * expected);
        // Simulated from rest at θ = 1e-6 over 1 s the angle grows like cosh(√a t).
        let mut x = Vector2::new(theta, 0.0);
        for k in 0..1000 {
            rk4_step(&plant, f64::from(k) * 1e-3, &mut x, &Vector1::new(0.0), 1e-3);
        }
        let linear = theta * a.sqrt().cosh();
        assert!((x[0] - linear).abs() < 1e-3 * linear, "{} vs {linear}", x[0]);
    }

    #[test]
    fn f32_and_f64_agree_over_a_short_simulation() {
        // Closed loop with a fixed stabilising state feedback, so that both runs stay bounded; 2 s at 1 ms.
        let p64 = InvertedPendulum::<f64>::default();
        let p32 = InvertedPendulum::<f32>::default();
        let (mut x64, mut x32) = (
            InvertedPendulum::<f64>::initial_state(),
            InvertedPendulum::<f32>::initial_state(),
        );
        for k in 0..2000 {
            let u64 = Vector1::new(-60.0 * x64[0] - 10.0 * x64[1]);
            let u32 = Vector1::new(-60.0 * x32[0] - 10.0 * x32[1]);
            rk4_step(&p64, f64::from(k) * 1e-3, &mut x64, &u64, 1e-3);
            rk4_step(&p32, k as f32 * 1e-3, &mut x32, &u32, 1e-3);
        }
        for (a, b) in x64.iter().zip(x32.iter()) {
            assert!((a - f64::from(*b)).abs() < 1e-4, "{a} vs {b}");
        }
    }
}
