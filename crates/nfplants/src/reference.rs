//! Desired trajectories `y_d(t)` and their time derivatives, as the controller's error `e_i` and consequent
//! `r_i = y_id^(p) − α_i·e_i` (24) need them.
//!
//! Both of the paper's references are sums of sinusoids, whose derivatives of every order are exact:
//!
//! ```text
//! y(t)     = a sin ωt + b cos ωt
//! y^(k)(t) = ω^k (a sin^(k) ωt + b cos^(k) ωt),   sin' = cos, cos' = −sin
//!
//! pendulum (section 7.1):  y_d  = π/15 sin t + π/30 cos t
//! robot (60):              q_1d = π/12 sin(0.5πt)
//!                          q_2d = 2.5π/12 cos(0.5πt) + 2.5π/24 cos(0.25πt)
//! ```

use nalgebra::{SMatrix, SVector};
use nfcore::Real;

/// A desired trajectory of `U` outputs with time derivatives of any order.
pub trait Reference<T: Real, const U: usize> {
    /// The `order`-th time derivative `y_d^(order)(t)` of every output (`order = 0` is `y_d` itself).
    fn derivative(&self, order: usize, t: T) -> SVector<T, U>;

    /// The target of a controller of order `P` at `t`: column `i` of the matrix is `(y_id, …, y_id^(P−1))`, the
    /// vector holds `y_id^(P)`; the same values as [`derivative`](Reference::derivative), computed at once.
    fn target<const P: usize>(&self, t: T) -> (SMatrix<T, P, U>, SVector<T, U>) {
        let mut trajectory = SMatrix::<T, P, U>::zeros();
        for order in 0..P {
            for (i, &v) in self.derivative(order, t).iter().enumerate() {
                if let Some(entry) = trajectory.get_mut((order, i)) {
                    *entry = v;
                }
            }
        }
        (trajectory, self.derivative(P, t))
    }

    /// The desired state `x_d(t)`, stacked like the plant's state (`x_d = (x_1d, …, x_nd)`,
    /// `x_id = (y_id, …, y_id^(p-1))`) with `p = N / U`; `x − x_d` is the tracking error `(e_1, …, e_n)`.
    fn desired_state<const N: usize>(&self, t: T) -> SVector<T, N> {
        let p = N.checked_div(U).unwrap_or(0);
        let mut state = SVector::<T, N>::zeros();
        for order in 0..p {
            for (i, value) in self.derivative(order, t).iter().enumerate() {
                if let Some(entry) = i.checked_mul(p).and_then(|k| state.get_mut(k + order)) {
                    *entry = *value;
                }
            }
        }
        state
    }
}

/// One sinusoid `a sin ωt + b cos ωt`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sinusoid<T> {
    /// Amplitude `a` of `sin ωt`.
    pub sine: T,
    /// Amplitude `b` of `cos ωt`.
    pub cosine: T,
    /// Angular frequency `ω` in rad/s.
    pub frequency: T,
}

impl<T: Real> Sinusoid<T> {
    /// `a sin ωt + b cos ωt`.
    pub fn new(sine: T, cosine: T, frequency: T) -> Self {
        Self {
            sine,
            cosine,
            frequency,
        }
    }

    /// The zero signal (pads a sum of fewer terms).
    pub fn zero() -> Self {
        Self::new(T::zero(), T::zero(), T::zero())
    }

    /// The `order`-th time derivative at `t`.
    ///
    /// ```
    /// use nfplants::Sinusoid;
    /// let y = Sinusoid::new(1.0_f64, 0.0, 2.0); // sin 2t
    /// assert!((y.derivative(2, 0.3) + 4.0 * (0.6_f64).sin()).abs() < 1e-15);
    /// ```
    pub fn derivative(&self, order: usize, t: T) -> T {
        self.derivative_from((self.frequency * t).sin_cos(), order)
    }

    /// The `order`-th derivative from `(sin ωt, cos ωt)`, so that several orders share the trigonometry.
    fn derivative_from(&self, (s, c): (T, T), order: usize) -> T {
        let (a, b) = (self.sine, self.cosine);
        // The derivatives of (sin, cos) cycle with period 4: (sin, cos) → (cos, −sin) → (−sin, −cos) → …
        let value = match order % 4 {
            0 => a * s + b * c,
            1 => a * c - b * s,
            2 => -(a * s + b * c),
            _ => b * s - a * c,
        };
        value * power(self.frequency, order)
    }
}

/// `x^n` by binary powering: the multiplications of the run-time `powi` in its order, so that the value is the same
/// whether or not the compiler knows `x` and `n`. It folds `powi` of constants to the correctly rounded power
/// instead, which can differ in the last bit (1.3³: 2.197 folded, 2.1970000000000005 multiplied), and
/// [`Reference::target`] of a constant reference would then differ from [`Reference::derivative`] in release builds.
fn power<T: Real>(mut x: T, mut n: usize) -> T {
    let mut result = T::one();
    loop {
        if n % 2 == 1 {
            result *= x;
        }
        n /= 2;
        if n == 0 {
            return result;
        }
        x *= x;
    }
}

/// A reference of `U` outputs, each a sum of `K` sinusoids: `y_id(t) = Σ_k terms[i][k](t)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sinusoids<T, const K: usize, const U: usize> {
    /// The terms of each output.
    pub terms: [[Sinusoid<T>; K]; U],
}

impl<T: Real, const K: usize, const U: usize> Sinusoids<T, K, U> {
    /// The reference whose output `i` is the sum of `terms[i]`.
    pub fn new(terms: [[Sinusoid<T>; K]; U]) -> Self {
        Self { terms }
    }
}

impl<T: Real, const K: usize, const U: usize> Reference<T, U> for Sinusoids<T, K, U> {
    fn derivative(&self, order: usize, t: T) -> SVector<T, U> {
        SVector::from_fn(|i, _| {
            self.terms.get(i).map_or_else(T::zero, |sum| {
                sum.iter().fold(T::zero(), |acc, term| acc + term.derivative(order, t))
            })
        })
    }

    /// One `sin_cos` per term for all orders; each order's sum adds the terms in the same order as
    /// [`derivative`](Reference::derivative), so the values are equal bit for bit.
    fn target<const P: usize>(&self, t: T) -> (SMatrix<T, P, U>, SVector<T, U>) {
        let mut trajectory = SMatrix::<T, P, U>::zeros();
        let mut feedforward = SVector::<T, U>::zeros();
        for (i, sum) in self.terms.iter().enumerate() {
            for term in sum {
                let trig = (term.frequency * t).sin_cos();
                for order in 0..P {
                    if let Some(entry) = trajectory.get_mut((order, i)) {
                        *entry += term.derivative_from(trig, order);
                    }
                }
                if let Some(entry) = feedforward.get_mut(i) {
                    *entry += term.derivative_from(trig, P);
                }
            }
        }
        (trajectory, feedforward)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A reference with several orders, frequencies and phases, to check against finite differences.
    fn example() -> Sinusoids<f64, 2, 2> {
        Sinusoids::new([
            [Sinusoid::new(0.7, -0.2, 1.3), Sinusoid::new(0.0, 0.4, 0.25)],
            [Sinusoid::new(-1.1, 0.5, 3.0), Sinusoid::zero()],
        ])
    }

    #[test]
    fn derivatives_match_central_differences() {
        // Central difference error ≈ h²/6 |y'''| ≤ 1e-8 · 27 · 1.3 / 6 for h = 1e-4; rounding ≈ 1e-16 / h.
        let reference = example();
        let h = 1e-4;
        for order in 0..4 {
            for k in 0..50 {
                let t = -3.0 + 0.17 * f64::from(k);
                let numeric = (reference.derivative(order, t + h) - reference.derivative(order, t - h)) / (2.0 * h);
                let exact = reference.derivative(order + 1, t);
                let tolerance = 1e-6 * 3f64.powi(order as i32 + 3);
                assert!(
                    (numeric - exact).amax() < tolerance,
                    "order {order} at t = {t}: {numeric} vs {exact}"
                );
            }
        }
    }

    #[test]
    fn fourth_derivative_of_a_sinusoid_is_omega_to_the_fourth_times_itself() {
        let y = Sinusoid::new(0.3, -0.8, 1.7);
        for k in 0..20 {
            let t = 0.37 * f64::from(k);
            let expected = 1.7f64.powi(4) * y.derivative(0, t);
            assert!((y.derivative(4, t) - expected).abs() < 1e-12);
        }
    }

    #[test]
    fn power_multiplies_as_powi_at_run_time() {
        // Against `powi` with its arguments hidden from the optimiser, so that it is not folded.
        use std::hint::black_box;
        for x in [1.3_f64, 0.25, 3.0, -1.7, 0.1, 12.345] {
            for n in 0..12 {
                let expected = black_box(x).powi(black_box(n));
                assert_eq!(power(x, n as usize).to_bits(), expected.to_bits(), "{x}^{n}");
            }
        }
        assert_eq!(
            power(1.3_f32, 3).to_bits(),
            black_box(1.3_f32).powi(black_box(3)).to_bits()
        );
    }

    #[test]
    fn the_target_equals_the_derivatives_bit_for_bit() {
        let reference = example();
        for k in 0..100 {
            let t = -7.0 + 0.31 * f64::from(k);
            let (trajectory, feedforward) = reference.target::<3>(t);
            for order in 0..3 {
                let d = reference.derivative(order, t);
                assert_eq!((trajectory[(order, 0)], trajectory[(order, 1)]), (d[0], d[1]));
            }
            assert_eq!(feedforward, reference.derivative(3, t));
        }
    }

    #[test]
    fn desired_state_stacks_each_output_with_its_derivatives() {
        let reference = example();
        let t = 0.9;
        let xd: SVector<f64, 4> = reference.desired_state(t);
        let (y, dy) = (reference.derivative(0, t), reference.derivative(1, t));
        assert_eq!(xd, SVector::<f64, 4>::new(y[0], dy[0], y[1], dy[1]));
    }
}
