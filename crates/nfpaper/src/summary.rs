//! The statistics of a closed-loop run, accumulated step by step without storing the trajectory: the one
//! implementation behind the native loop's summary and that of a loop driven from Python.
//!
//! ```text
//! e_i(t_k) = y_i(t_k) − y_id(t_k)                                  the true tracking error (not the measured one)
//! rms_error_i = sqrt(Σ_k e_i² / K),   max_error_i = max_k |e_i|     over the K steps taken
//! tail: the steps with t_k ≥ K_planned·dt − window                 (the last `window` seconds of the run)
//! peak_u_i = max_k |u_i|                                           the commanded input
//! time_saturated = dt · #{k : the actuator limited some input}     saturation or rate limit
//! ```

use nalgebra::SVector;
use nfcore::Real;

/// The statistics of one closed-loop run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary<T, const U: usize> {
    /// RMS of the position error `y_i − y_id` over the steps taken.
    pub rms_error: [T; U],
    /// Largest `|y_i − y_id|`.
    pub max_error: [T; U],
    /// RMS of the position error over the last `window` seconds (NaN if no step fell in the window).
    pub rms_error_tail: [T; U],
    /// Largest `|y_i − y_id|` over the last `window` seconds (NaN if no step fell in the window).
    pub max_error_tail: [T; U],
    /// Largest commanded `|u_i|`.
    pub peak_u: [T; U],
    /// Time (s) in which the actuator limited some input (saturation or rate limit).
    pub time_saturated: T,
    /// Fraction of steps inside the deadzone.
    pub deadzone_fraction: T,
    /// Steps in which the supervisor changed Ĝ.
    pub supervisor_interventions: u64,
    /// Parameter components the projection acted on, summed over the steps.
    pub projections: u64,
    /// Steps taken.
    pub steps: u64,
    /// The time of the step at which the run stopped early (a non-finite or out-of-range state or input, or a
    /// controller error); `None` if it ran to the end.
    pub diverged_at: Option<T>,
}

/// What a step contributes besides the error and the input.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepFlags {
    /// Whether adaptation held still (deadzone (36)).
    pub in_deadzone: bool,
    /// Whether the supervisor changed Ĝ.
    pub supervised: bool,
    /// Parameter components the projection acted on.
    pub projected: u64,
    /// Whether the actuator limited some input.
    pub saturated: bool,
}

/// The running sums of a [`Summary`].
#[derive(Clone, Copy, Debug)]
pub struct Statistics<T, const U: usize> {
    sum: [T; U],
    max: [T; U],
    tail_sum: [T; U],
    tail_max: [T; U],
    peak_u: [T; U],
    steps: u64,
    tail_steps: u64,
    deadzone: u64,
    supervised: u64,
    projections: u64,
    saturated: u64,
    dt: T,
    tail_start: T,
}

impl<T: Real, const U: usize> Statistics<T, U> {
    /// Empty statistics of a run of `steps` periods of `dt` whose tail is the last `window` seconds.
    pub fn new(dt: T, steps: u64, window: T) -> Self {
        let zero = [T::zero(); U];
        Self {
            sum: zero,
            max: zero,
            tail_sum: zero,
            tail_max: zero,
            peak_u: zero,
            steps: 0,
            tail_steps: 0,
            deadzone: 0,
            supervised: 0,
            projections: 0,
            saturated: 0,
            dt,
            tail_start: T::lit(steps as f64) * dt - window,
        }
    }

    /// Adds the step at time `t` with tracking error `error` and commanded input `u`.
    pub fn record(&mut self, t: T, error: &SVector<T, U>, u: &SVector<T, U>, flags: StepFlags) {
        let in_tail = t >= self.tail_start;
        self.steps += 1;
        self.tail_steps += u64::from(in_tail);
        self.deadzone += u64::from(flags.in_deadzone);
        self.supervised += u64::from(flags.supervised);
        self.projections += flags.projected;
        self.saturated += u64::from(flags.saturated);
        for (i, (&e, &ui)) in error.iter().zip(u.iter()).enumerate().take(U) {
            let (square, size) = (e * e, e.abs());
            self.sum[i] += square;
            self.max[i] = self.max[i].max(size);
            self.peak_u[i] = self.peak_u[i].max(ui.abs());
            if in_tail {
                self.tail_sum[i] += square;
                self.tail_max[i] = self.tail_max[i].max(size);
            }
        }
    }

    /// The summary of the steps recorded; `diverged_at` is the time the run stopped early, if it did.
    pub fn finish(&self, diverged_at: Option<T>) -> Summary<T, U> {
        let n = T::lit(self.steps.max(1) as f64);
        let tail_n = T::lit(self.tail_steps as f64);
        let nan = T::zero() / T::zero();
        let tail = |values: [T; U], f: &dyn Fn(T) -> T| {
            if self.tail_steps == 0 { [nan; U] } else { values.map(f) }
        };
        Summary {
            rms_error: self.sum.map(|s| (s / n).sqrt()),
            max_error: self.max,
            rms_error_tail: tail(self.tail_sum, &|s| (s / tail_n).sqrt()),
            max_error_tail: tail(self.tail_max, &|m| m),
            peak_u: self.peak_u,
            time_saturated: T::lit(self.saturated as f64) * self.dt,
            deadzone_fraction: T::lit(self.deadzone as f64) / n,
            supervisor_interventions: self.supervised,
            projections: self.projections,
            steps: self.steps,
            diverged_at,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    #[test]
    fn statistics_match_a_direct_computation() {
        // 10 steps of 0.1 s, tail = the last 0.35 s: t = 0.7, 0.8, 0.9 (t ≥ 1.0 − 0.35 = 0.65).
        let mut stats = Statistics::<f64, 2>::new(0.1, 10, 0.35);
        let errors: [(f64, f64); 10] = core::array::from_fn(|k| ((k as f64 - 4.0) * 0.5, (k as f64).sin()));
        for (k, &(a, b)) in errors.iter().enumerate() {
            let flags = StepFlags {
                in_deadzone: k % 2 == 0,
                supervised: k == 3,
                projected: k as u64,
                saturated: k >= 8,
            };
            stats.record(
                k as f64 * 0.1,
                &Vector2::new(a, b),
                &Vector2::new(-(k as f64), 1.0),
                flags,
            );
        }
        let s = stats.finish(None);
        let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
        let first: std::vec::Vec<f64> = errors.iter().map(|e| e.0).collect();
        let second: std::vec::Vec<f64> = errors.iter().map(|e| e.1).collect();
        assert!((s.rms_error[0] - rms(&first)).abs() < 1e-15);
        assert!((s.rms_error[1] - rms(&second)).abs() < 1e-15);
        assert!((s.rms_error_tail[0] - rms(&first[7..])).abs() < 1e-15);
        assert_eq!(s.max_error, [2.5, second.iter().fold(0.0_f64, |m, x| m.max(x.abs()))]);
        assert_eq!(s.max_error_tail[0], 2.5);
        assert_eq!(s.peak_u, [9.0, 1.0]);
        assert_eq!(
            (s.deadzone_fraction, s.supervisor_interventions, s.projections),
            (0.5, 1, 45)
        );
        assert!((s.time_saturated - 0.2).abs() < 1e-15);
        assert_eq!((s.steps, s.diverged_at), (10, None));
    }

    #[test]
    fn an_empty_tail_is_nan() {
        let mut stats = Statistics::<f64, 1>::new(0.1, 100, 1.0);
        stats.record(
            0.0,
            &nalgebra::Vector1::new(1.0),
            &nalgebra::Vector1::new(0.0),
            StepFlags::default(),
        );
        let s = stats.finish(Some(0.0));
        assert!(s.rms_error_tail[0].is_nan() && s.max_error_tail[0].is_nan());
        assert_eq!((s.rms_error[0], s.diverged_at), (1.0, Some(0.0)));
    }
}
