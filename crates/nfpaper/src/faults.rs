//! Faults and uncertainty between the plant and the controller, each optional and seeded: what a robustness run
//! adds to the ideal loop of Fig. 7.
//!
//! ```text
//! measurement   x̃_k = Q(x_k + σ ⊙ n_k),   n_k ~ N(0, I) (SplitMix64 + Box-Muller),  Q(v) = q·round(v/q)
//!               missing (NaN) for t_k in a dropout interval [t_start, t_end)
//! actuation     ū_k = u_{k−d} (0 for k < d)                        a delay of d control periods
//!               v_k = clamp(ū_k, −u_max, u_max)                     saturation
//!               u_k^applied = clamp(v_k, u_{k−1}^applied ± r·dt)    rate limit, from rest (u_{−1} = 0)
//! payload       from t_payload on the plant carries factor × its payload mass
//! ```
//!
//! Sizes are runtime (`Vec`s, empty = no such fault), so that one implementation serves the native loop of the
//! built-in plants and a loop of any size driven from Python.

use alloc::vec::Vec;
use nfcore::{Error, Real, Result};

use crate::rng::SplitMix64;

/// Longest delay, control periods.
pub const MAX_DELAY: usize = 1 << 20;
/// Most dropout intervals.
pub const MAX_DROPOUTS: usize = 1 << 16;

/// The faults of a run; `Default` is none.
#[derive(Clone, Debug, PartialEq)]
pub struct Faults<T> {
    /// Standard deviation of the Gaussian measurement noise on each state entry (empty: none).
    pub noise_std: Vec<T>,
    /// Quantisation step of each measured state entry (empty, or 0 for an entry: none).
    pub quantisation: Vec<T>,
    /// Saturation `|u_i| ≤ u_max,i` of each input (empty: none; infinity for an input: none).
    pub u_max: Vec<T>,
    /// Rate limit `|du_i/dt| ≤ r_i` of each input, per second (empty: none; infinity for an input: none).
    pub rate_limit: Vec<T>,
    /// Delay between measurement and actuation, in control periods.
    pub delay: usize,
    /// Intervals `[t_start, t_end)` in which the measurement is missing.
    pub dropouts: Vec<(T, T)>,
    /// `(t, factor)`: from `t` on the plant carries `factor` times its payload mass.
    pub payload: Option<(T, T)>,
    /// Whether the controller is told the limits `u_max` (saturation-aware adaptation, nfcore's
    /// `StepOptions::input_limits`) rather than only the plant receiving the limited input.
    pub saturation_aware: bool,
    /// Whether a missing measurement is given to the controller as missing (it holds its last control and does
    /// not adapt, nfcore's `StepOptions::on_missing`) rather than as the last measurement present.
    pub hold_missing: bool,
}

impl<T> Default for Faults<T> {
    fn default() -> Self {
        Self {
            noise_std: Vec::new(),
            quantisation: Vec::new(),
            u_max: Vec::new(),
            rate_limit: Vec::new(),
            delay: 0,
            dropouts: Vec::new(),
            payload: None,
            saturation_aware: false,
            hold_missing: false,
        }
    }
}

/// `Ok(())` if `values` is empty or has `len` entries.
fn sized<T>(name: &'static str, values: &[T], len: usize) -> Result<()> {
    if values.is_empty() || values.len() == len {
        Ok(())
    } else {
        Err(Error::Dimension {
            name,
            expected: len,
            found: values.len(),
        })
    }
}

/// `Ok(())` if every value is finite and `≥ 0`.
fn non_negative<T: Real>(name: &'static str, values: &[T]) -> Result<()> {
    for &v in values {
        if !v.is_finite() {
            return Err(Error::NonFinite(name));
        }
        if v < T::zero() {
            return Err(Error::OutOfRange {
                name,
                value: v.to_f64(),
                min: 0.0,
                max: f64::INFINITY,
            });
        }
    }
    Ok(())
}

/// `Ok(())` if every value is `> 0` (infinity allowed: no limit).
fn limits<T: Real>(name: &'static str, values: &[T]) -> Result<()> {
    for &v in values {
        if v.partial_cmp(&T::zero()).is_none() {
            return Err(Error::NonFinite(name));
        }
        if v <= T::zero() {
            return Err(Error::NonPositive(name));
        }
    }
    Ok(())
}

impl<T: Real> Faults<T> {
    /// Whether no fault is set.
    pub fn is_none(&self) -> bool {
        *self == Self::default()
    }

    /// Checks the faults for a plant with `states` state entries and `inputs` inputs.
    ///
    /// # Errors
    /// [`Error::Dimension`] for a per-state or per-input list of another length, [`Error::NonFinite`],
    /// [`Error::NonPositive`] or [`Error::OutOfRange`] for a bad value, each naming the field.
    pub fn validate(&self, states: usize, inputs: usize) -> Result<()> {
        sized("noise_std", &self.noise_std, states)?;
        sized("quantisation", &self.quantisation, states)?;
        sized("u_max", &self.u_max, inputs)?;
        sized("rate_limit", &self.rate_limit, inputs)?;
        non_negative("noise_std", &self.noise_std)?;
        non_negative("quantisation", &self.quantisation)?;
        limits("u_max", &self.u_max)?;
        limits("rate_limit", &self.rate_limit)?;
        if self.delay > MAX_DELAY {
            return Err(Error::OutOfRange {
                name: "delay",
                value: self.delay as f64,
                min: 0.0,
                max: MAX_DELAY as f64,
            });
        }
        if self.dropouts.len() > MAX_DROPOUTS {
            return Err(Error::OutOfRange {
                name: "dropouts (count)",
                value: self.dropouts.len() as f64,
                min: 0.0,
                max: MAX_DROPOUTS as f64,
            });
        }
        for &(start, end) in &self.dropouts {
            if !(start.is_finite() && end.is_finite()) {
                return Err(Error::NonFinite("dropouts"));
            }
            if end <= start {
                return Err(Error::Inconsistent(
                    "each dropout interval (t_start, t_end) needs t_start < t_end",
                ));
            }
        }
        if self.saturation_aware && self.u_max.is_empty() {
            return Err(Error::Inconsistent("saturation_aware needs the limits u_max"));
        }
        if let Some((t, factor)) = self.payload {
            if !(t.is_finite() && factor.is_finite()) {
                return Err(Error::NonFinite("payload"));
            }
            if factor <= T::zero() {
                return Err(Error::NonPositive("payload factor"));
            }
        }
        Ok(())
    }
}

/// The faults of a run in action: the seeded noise, the delay line and the actuator's last input.
#[derive(Clone, Debug)]
pub struct FaultChannel<T> {
    faults: Faults<T>,
    rng: SplitMix64,
    dt: T,
    /// The last `delay + 1` commands, a ring indexed by step.
    commands: Vec<T>,
    /// The input applied in the previous step.
    applied: Vec<T>,
    inputs: usize,
    step: usize,
}

impl<T: Real> FaultChannel<T> {
    /// The channel of `faults` (validated for `states` and `inputs`) at control period `dt`, noise seeded by
    /// `seed`.
    ///
    /// # Errors
    /// [`Faults::validate`]'s.
    pub fn new(faults: Faults<T>, states: usize, inputs: usize, dt: T, seed: u64) -> Result<Self> {
        faults.validate(states, inputs)?;
        let slots = (faults.delay + 1).checked_mul(inputs).ok_or(Error::OutOfRange {
            name: "delay",
            value: faults.delay as f64,
            min: 0.0,
            max: MAX_DELAY as f64,
        })?;
        Ok(Self {
            commands: alloc::vec![T::zero(); slots],
            applied: alloc::vec![T::zero(); inputs],
            faults,
            rng: SplitMix64::new(seed),
            dt,
            inputs,
            step: 0,
        })
    }

    /// The faults.
    pub fn faults(&self) -> &Faults<T> {
        &self.faults
    }

    /// A standard normal sample (Box-Muller, the cosine branch).
    fn gaussian(&mut self) -> T {
        // 1 − U lies in (0, 1], so the logarithm is finite.
        let radius = (T::lit(-2.0) * T::lit(1.0 - self.rng.uniform(0.0, 1.0)).ln()).sqrt();
        radius * (T::two_pi() * T::lit(self.rng.uniform(0.0, 1.0))).cos()
    }

    /// Whether the measurement at time `t` is missing.
    pub fn missing(&self, t: T) -> bool {
        self.faults.dropouts.iter().any(|&(start, end)| t >= start && t < end)
    }

    /// Writes the measurement of the true state `x` at time `t` into `out` (NaN in every entry while it is
    /// missing); returns whether it is present. The noise is drawn whether or not the measurement is missing,
    /// so a dropout does not shift the noise of later steps.
    pub fn measure(&mut self, t: T, x: &[T], out: &mut [T]) -> bool {
        for (i, (o, &v)) in out.iter_mut().zip(x).enumerate() {
            let std = self.faults.noise_std.get(i).copied().unwrap_or_else(T::zero);
            let mut value = if std > T::zero() { v + std * self.gaussian() } else { v };
            let step = self.faults.quantisation.get(i).copied().unwrap_or_else(T::zero);
            if step > T::zero() {
                value = (value / step).round() * step;
            }
            *o = value;
        }
        let present = !self.missing(t);
        if !present {
            out.iter_mut().for_each(|o| *o = T::zero() / T::zero());
        }
        present
    }

    /// Writes the input the plant receives for the command `u` of this step into `out` (delay, saturation,
    /// rate limit); returns whether saturation or the rate limit changed it. Call once per step, in order.
    pub fn actuate(&mut self, u: &[T], out: &mut [T]) -> bool {
        let n = self.inputs;
        let slots = self.faults.delay + 1;
        let write = (self.step % slots) * n;
        if let Some(slot) = self.commands.get_mut(write..write + n) {
            slot.iter_mut().zip(u).for_each(|(s, &v)| *s = v);
        }
        let read = ((self.step + 1) % slots) * n;
        let delayed = self.step >= self.faults.delay;
        self.step += 1;
        let mut limited = false;
        for i in 0..n.min(out.len()) {
            let command = if delayed {
                self.commands.get(read + i).copied().unwrap_or_else(T::zero)
            } else {
                T::zero()
            };
            let mut value = command;
            if let Some(&bound) = self.faults.u_max.get(i) {
                value = value.clamp(-bound, bound);
            }
            let previous = self.applied.get(i).copied().unwrap_or_else(T::zero);
            if let Some(&rate) = self.faults.rate_limit.get(i) {
                let most = rate * self.dt;
                if most.is_finite() {
                    value = value.clamp(previous - most, previous + most);
                }
            }
            limited |= value != command;
            if let Some(a) = self.applied.get_mut(i) {
                *a = value;
            }
            if let Some(o) = out.get_mut(i) {
                *o = value;
            }
        }
        limited
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::vec;

    #[test]
    fn noise_is_seeded_gaussian_and_quantised() {
        let faults = Faults {
            noise_std: vec![0.5, 0.0],
            ..Default::default()
        };
        let mut channel = FaultChannel::new(faults.clone(), 2, 1, 1e-3, 7).unwrap();
        let mut samples = vec![];
        let mut out = [0.0; 2];
        for k in 0..20_000 {
            assert!(channel.measure(f64::from(k) * 1e-3, &[1.0, 2.0], &mut out));
            assert_eq!(out[1], 2.0);
            samples.push(out[0] - 1.0);
        }
        let mean = samples.iter().sum::<f64>() / samples.len() as f64;
        let var = samples.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / samples.len() as f64;
        // Standard errors: 0.5/sqrt(2e4) = 0.0035 for the mean, 0.25·sqrt(2/2e4) = 0.0025 for the variance.
        assert!(mean.abs() < 0.015, "{mean}");
        assert!((var - 0.25).abs() < 0.01, "{var}");
        let mut again = FaultChannel::new(faults, 2, 1, 1e-3, 7).unwrap();
        again.measure(0.0, &[1.0, 2.0], &mut out);
        assert_eq!(out[0] - 1.0, samples[0]);
        let mut quantised = FaultChannel::new(
            Faults {
                quantisation: vec![0.25, 0.0],
                ..Default::default()
            },
            2,
            1,
            1e-3,
            0,
        )
        .unwrap();
        quantised.measure(0.0, &[0.3, 0.3], &mut out);
        assert_eq!(out, [0.25, 0.3]);
    }

    #[test]
    fn dropouts_blank_the_measurement_in_their_intervals() {
        let faults = Faults {
            dropouts: vec![(0.5, 1.0)],
            ..Default::default()
        };
        let mut channel = FaultChannel::new(faults, 1, 1, 0.1, 0).unwrap();
        let mut out = [0.0];
        let present: std::vec::Vec<bool> = (0..12)
            .map(|k| channel.measure(f64::from(k) * 0.1, &[1.0], &mut out))
            .collect();
        assert_eq!(present.iter().filter(|p| !**p).count(), 5);
        assert!(present[4] && !present[5] && !present[9] && present[11]);
        channel.measure(0.7, &[1.0], &mut out);
        assert!(out[0].is_nan());
    }

    #[test]
    fn the_actuator_delays_saturates_and_limits_the_rate() {
        let faults = Faults {
            u_max: vec![2.0],
            rate_limit: vec![10.0],
            delay: 2,
            ..Default::default()
        };
        // dt = 0.1: at most 1.0 per step.
        let mut channel = FaultChannel::new(faults, 1, 1, 0.1, 0).unwrap();
        let commands = [5.0, 5.0, 5.0, 5.0, 5.0, -0.5, -0.5, 0.0];
        let expected = [0.0, 0.0, 1.0, 2.0, 2.0, 2.0, 2.0, 1.0];
        let mut out = [0.0];
        for (k, (&u, &want)) in commands.iter().zip(expected.iter()).enumerate() {
            let limited = channel.actuate(&[u], &mut out);
            assert_eq!(out[0], want, "step {k}");
            assert_eq!(limited, k >= 2, "step {k}");
        }
    }

    #[test]
    fn bad_faults_are_named() {
        let check = |f: Faults<f64>| f.validate(2, 1).unwrap_err();
        assert!(matches!(
            check(Faults {
                noise_std: vec![0.1],
                ..Default::default()
            }),
            Error::Dimension { name: "noise_std", .. }
        ));
        assert_eq!(
            check(Faults {
                u_max: vec![0.0],
                ..Default::default()
            }),
            Error::NonPositive("u_max")
        );
        assert_eq!(
            check(Faults {
                quantisation: vec![f64::NAN, 0.0],
                ..Default::default()
            }),
            Error::NonFinite("quantisation")
        );
        assert!(matches!(
            check(Faults {
                dropouts: vec![(2.0, 1.0)],
                ..Default::default()
            }),
            Error::Inconsistent(_)
        ));
        assert!(matches!(
            check(Faults {
                delay: MAX_DELAY + 1,
                ..Default::default()
            }),
            Error::OutOfRange { name: "delay", .. }
        ));
        assert_eq!(
            check(Faults {
                payload: Some((1.0, -2.0)),
                ..Default::default()
            }),
            Error::NonPositive("payload factor")
        );
    }
}
