//! The classic fourth-order Runge-Kutta step, with the input held constant over the step (zero-order hold, as a
//! controller running at the step's period applies it).
//!
//! ```text
//! k1 = F(t, x, u)
//! k2 = F(t + h/2, x + h/2 k1, u)
//! k3 = F(t + h/2, x + h/2 k2, u)
//! k4 = F(t + h, x + h k3, u)
//! x(t + h) ≈ x + h/6 (k1 + 2 k2 + 2 k3 + k4)
//! ```
//!
//! The local error is `O(h⁵)`; over a fixed horizon the error is `O(h⁴)`.

use nalgebra::SVector;
use nfcore::{Error, Real, Result};

use crate::checks::{INPUT_MAX, STATE_MAX, bounded, finite};
use crate::plant::Plant;

/// Advances `x` from `t` to `t + dt` by one RK4 step of `plant` with the input `u` held.
///
/// ```
/// use nfplants::{InvertedPendulum, rk4_step};
/// use nalgebra::{Vector1, Vector2};
///
/// // With g = 0, no force and no disturbance, a pole passing upright at 1 rad/s turns by ω·dt in a short step.
/// let pendulum = InvertedPendulum::<f64> { g: 0.0, disturbance_amplitude: 0.0, ..Default::default() };
/// let mut x = Vector2::new(0.0, 1.0);
/// rk4_step(&pendulum, 0.0, &mut x, &Vector1::new(0.0), 1e-3);
/// assert!((x[0] - 1e-3).abs() < 1e-9);
/// ```
pub fn rk4_step<T, P, const N: usize, const U: usize>(plant: &P, t: T, x: &mut SVector<T, N>, u: &SVector<T, U>, dt: T)
where
    T: Real,
    P: Plant<T, N, U> + ?Sized,
{
    let half = dt * T::lit(0.5);
    let k1 = plant.derivative(t, x, u);
    let k2 = plant.derivative(t + half, &(*x + k1 * half), u);
    let k3 = plant.derivative(t + half, &(*x + k2 * half), u);
    let k4 = plant.derivative(t + dt, &(*x + k3 * dt), u);
    *x += (k1 + (k2 + k3) * T::lit(2.0) + k4) * (dt / T::lit(6.0));
}

/// [`rk4_step`] with every argument checked: finite-in, finite-out.
///
/// `t` and `dt` must be finite (`dt > 0`), the state entries within ±[`STATE_MAX`]
/// and the inputs within ±[`INPUT_MAX`], and the plant's parameters valid; then the
/// step's result is finite; it is checked against the same range. On error `x` is unchanged.
///
/// ```
/// use nfplants::{InvertedPendulum, try_rk4_step};
/// use nalgebra::{Vector1, Vector2};
///
/// let plant = InvertedPendulum::<f64>::default();
/// let mut x = Vector2::new(0.1, 0.0);
/// assert!(try_rk4_step(&plant, 0.0, &mut x, &Vector1::new(1e200), 1e-3).is_err());
/// assert_eq!(x, Vector2::new(0.1, 0.0));
/// assert!(try_rk4_step(&plant, 0.0, &mut x, &Vector1::new(1.0), 1e-3).is_ok());
/// ```
///
/// # Errors
/// [`nfcore::Error::NonFinite`] or [`nfcore::Error::OutOfRange`] naming `t`, `dt`, `x` or `u` (or the
/// parameter), [`nfcore::Error::NonPositive`] for `dt ≤ 0`, and the same naming `x after the step` if the
/// result leaves the range.
pub fn try_rk4_step<T, P, const N: usize, const U: usize>(
    plant: &P,
    t: T,
    x: &mut SVector<T, N>,
    u: &SVector<T, U>,
    dt: T,
) -> Result<()>
where
    T: Real,
    P: Plant<T, N, U> + ?Sized,
{
    plant.validate()?;
    rk4_step_of_valid(plant, t, x, u, dt)
}

/// [`try_rk4_step`] for a plant already validated ([`Plant::validate`], once before a run): checks `t`, `dt`,
/// `x`, `u` and the result, not the plant's parameters.
///
/// # Errors
/// As [`try_rk4_step`], except for the parameters.
pub fn rk4_step_of_valid<T, P, const N: usize, const U: usize>(
    plant: &P,
    t: T,
    x: &mut SVector<T, N>,
    u: &SVector<T, U>,
    dt: T,
) -> Result<()>
where
    T: Real,
    P: Plant<T, N, U> + ?Sized,
{
    finite("t", t)?;
    finite("dt", dt)?;
    if dt <= T::zero() {
        return Err(Error::NonPositive("dt"));
    }
    bounded("x", x.iter(), STATE_MAX)?;
    bounded("u", u.iter(), INPUT_MAX)?;
    let mut next = *x;
    rk4_step(plant, t, &mut next, u, dt);
    // The result stays in the range the next step accepts: a run that leaves it stops at the step that did.
    bounded("x after the step", next.iter(), STATE_MAX)?;
    *x = next;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{InvertedPendulum, TwoLinkRobot};
    use nalgebra::{Vector1, Vector2, Vector4};
    use proptest::prelude::*;

    /// A value spread log-uniformly over `[1e-6, 1e6]`.
    fn physical() -> impl Strategy<Value = f64> {
        (-6.0..=6.0f64).prop_map(|e| 10f64.powf(e).clamp(1e-6, 1e6))
    }

    /// A signed value up to `max` in magnitude, log-spread, including the extremes.
    fn signed(max: f64) -> impl Strategy<Value = f64> {
        prop_oneof![
            Just(max),
            Just(-max),
            Just(0.0),
            (-1.0..1.0f64).prop_map(move |s| s * max),
            (-12.0..0.0f64, any::<bool>()).prop_map(move |(e, neg)| if neg {
                -max * 10f64.powf(e)
            } else {
                max * 10f64.powf(e)
            })
        ]
    }

    proptest! {
        #[test]
        fn a_pendulum_step_within_the_ranges_is_finite(
            (g, mc, m, l) in (0.0..=1e3f64, physical(), physical(), physical()),
            x in proptest::array::uniform2(signed(STATE_MAX)),
            u in signed(INPUT_MAX),
            t in signed(1e9),
        ) {
            let plant = InvertedPendulum { g, cart_mass: mc, pole_mass: m, half_length: l, disturbance_amplitude: 1e6 };
            let mut state = Vector2::from(x);
            rk4_step(&plant, t, &mut state, &Vector1::new(u), 1e-3);
            prop_assert!(state.iter().all(|v| v.is_finite()), "{:?}", state);
            let mut checked = Vector2::from(x);
            match try_rk4_step(&plant, t, &mut checked, &Vector1::new(u), 1e-3) {
                Ok(()) => prop_assert_eq!(checked, state),
                Err(e) => prop_assert!(matches!(e, Error::OutOfRange { name: "x after the step", .. }), "{:?}", e),
            }
        }

        #[test]
        fn a_checked_robot_step_within_the_ranges_is_finite_or_says_so(
            (l1, l2, r1, r2) in (physical(), physical(), physical(), physical()),
            (j1, j2, m1, m2) in (physical(), physical(), physical(), physical()),
            x in proptest::array::uniform4(signed(STATE_MAX)),
            u in proptest::array::uniform2(signed(INPUT_MAX)),
            k in signed(1e6),
        ) {
            let plant = TwoLinkRobot {
                l1, l2, r1, r2, j1, j2, m1, m2, g: 1e3,
                friction: nalgebra::Matrix2::repeat(k),
                disturbance_amplitude: Vector2::repeat(k),
                ..TwoLinkRobot::default()
            };
            // At the extremes M(q) = 1e30-sized entries can cancel in det M, so the raw step may not be finite;
            // the checked step then says so, naming the result.
            let mut checked = Vector4::from(x);
            match try_rk4_step(&plant, 0.5, &mut checked, &Vector2::from(u), 1e-3) {
                Ok(()) => prop_assert!(checked.iter().all(|v| v.is_finite() && v.abs() <= STATE_MAX)),
                Err(e) => prop_assert!(
                    matches!(e, Error::OutOfRange { name: "x after the step", .. } | Error::NonFinite("x after the step")),
                    "{:?}", e
                ),
            }
        }
    }

    #[test]
    fn out_of_range_arguments_are_named_and_leave_the_state() {
        let plant = InvertedPendulum::<f64>::default();
        let x0 = Vector2::new(0.1, 0.2);
        let cases: [(f64, Vector2<f64>, f64, f64, &str); 6] = [
            (f64::NAN, x0, 0.0, 1e-3, "t"),
            (0.0, Vector2::new(f64::INFINITY, 0.0), 0.0, 1e-3, "x"),
            (0.0, Vector2::new(2e6, 0.0), 0.0, 1e-3, "x"),
            (0.0, x0, f64::NAN, 1e-3, "u"),
            (0.0, x0, 1e200, 1e-3, "u"),
            (0.0, x0, 0.0, f64::INFINITY, "dt"),
        ];
        for (t, x, u, dt, name) in cases {
            let mut state = x;
            let error = try_rk4_step(&plant, t, &mut state, &Vector1::new(u), dt).unwrap_err();
            let named = match error {
                Error::NonFinite(n) | Error::NonPositive(n) | Error::OutOfRange { name: n, .. } => n,
                other => panic!("{other:?}"),
            };
            assert_eq!(named, name);
            assert!(state == x || state.iter().any(|v| !v.is_finite()));
        }
        let bad = InvertedPendulum::<f64> {
            half_length: 5e-324,
            ..Default::default()
        };
        let mut state = x0;
        assert!(matches!(
            try_rk4_step(&bad, 0.0, &mut state, &Vector1::new(0.0), 1e-3),
            Err(Error::OutOfRange {
                name: "half_length",
                ..
            })
        ));
        assert_eq!(state, x0);
    }
}
