//! # nffirmware
//!
//! The inverted pendulum closed loop of §7 (Fig. 10) as a microcontroller runs it: the design and the initial
//! parameters of [`nfpaper::pendulum`], the plant [`nfplants::InvertedPendulum`] integrated by
//! [`nfplants::rk4_step`], the adaptive controller with fixed sizes, all in `f32` and without an allocator.
//!
//! The same code builds for the host, where it also runs in `f64`, so the firmware's figures can be checked
//! against the host's and the bound [`TAIL_RMS_BOUND`] stated from their difference.
#![cfg_attr(not(test), no_std)]

use nfcore::{Real, Result};
use nfpaper::pendulum::{self, PendulumController};
use nfpaper::{Summary, run};
use nfplants::InvertedPendulum;

/// The seed of the random initial centres (the host reproduction's first run).
pub const SEED: u64 = 0;
/// The control steps of one run: [`pendulum::DURATION`] at [`pendulum::DT`], 20 s at 1 kHz.
pub const STEPS: u64 = 20_000;
/// The window of the tail statistics, s: the last 5 s, after the adaptation transient.
pub const TAIL: f64 = 5.0;
/// The host's `f64` run for [`SEED`]: RMS tracking error over the last [`TAIL`] seconds, rad.
pub const HOST_TAIL_RMS: f32 = 0.048_599;
/// The host's `f64` run for [`SEED`]: RMS tracking error over the whole run, rad.
pub const HOST_RMS: f32 = 0.143_696;
/// How far the firmware's RMS errors may lie from the host's `f64` ones, rad.
///
/// On the host the `f32` and `f64` runs of seeds 0-4 differ by at most 1.5e-7 rad in the tail RMS and 3.3e-7 rad
/// in the whole-run RMS; the tolerance leaves a margin of over 300 for the target's `libm` and its rounding
/// order, and is still 0.2 % of the tail error: a firmware that adapted differently would miss it.
pub const TOLERANCE: f32 = 1e-4;
/// The accepted range of the tail RMS error, rad: [`HOST_TAIL_RMS`] ± [`TOLERANCE`].
pub const TAIL_RMS_BOUND: (f32, f32) = (HOST_TAIL_RMS - TOLERANCE, HOST_TAIL_RMS + TOLERANCE);

/// Runs the pendulum of §7 for `seed`: builds the controller in this stack frame, then [`control_loop`].
///
/// # Errors
/// The design's errors (none for the paper's values) and [`control_loop`]'s.
pub fn pendulum<T: Real>(seed: u64) -> Result<Summary<T, 1>> {
    let mut controller = pendulum::controller::<T>(seed)?;
    control_loop(&mut controller)
}

/// The control loop alone: 20 s at 1 kHz of `controller` on the pendulum, from its initial state.
///
/// Never inlined, so that the firmware's call graph has it as one root: `scripts/firmware` checks which panics
/// are reachable from it.
///
/// # Errors
/// The controller's errors ([`nfcore::Error::NonFinite`] if the loop diverged).
#[inline(never)]
pub fn control_loop<T: Real>(controller: &mut PendulumController<T>) -> Result<Summary<T, 1>> {
    run(
        controller,
        &InvertedPendulum::default(),
        &InvertedPendulum::reference(),
        InvertedPendulum::initial_state(),
        T::lit(pendulum::DT),
        STEPS,
        T::lit(TAIL),
        |_| {},
    )
}

/// Whether a run meets the bounds: every step taken and both RMS errors within [`TOLERANCE`] of the host's `f64`
/// run (a NaN fails).
pub fn acceptable(summary: &Summary<f32, 1>) -> bool {
    let [tail] = summary.rms_error_tail;
    let [rms] = summary.rms_error;
    summary.steps == STEPS && (tail - HOST_TAIL_RMS).abs() <= TOLERANCE && (rms - HOST_RMS).abs() <= TOLERANCE
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_f32_run_meets_the_bound() {
        let summary = pendulum::<f32>(SEED).unwrap();
        assert!(acceptable(&summary), "{summary:?}");
    }

    #[test]
    fn the_host_figures_are_those_of_the_f64_run() {
        let summary = pendulum::<f64>(SEED).unwrap();
        assert!(
            (summary.rms_error_tail[0] - f64::from(HOST_TAIL_RMS)).abs() < 1e-6,
            "{summary:?}"
        );
        assert!((summary.rms_error[0] - f64::from(HOST_RMS)).abs() < 1e-6, "{summary:?}");
    }

    #[test]
    fn f32_and_f64_agree_well_inside_the_tolerance() {
        // The margin the bound rests on: f32 and f64 agree to within 1/100 of TOLERANCE for every seed.
        for seed in 0..5 {
            let single = pendulum::<f32>(seed).unwrap();
            let double = pendulum::<f64>(seed).unwrap();
            for (s, d) in [
                (single.rms_error_tail[0], double.rms_error_tail[0]),
                (single.rms_error[0], double.rms_error[0]),
            ] {
                assert!(
                    (f64::from(s) - d).abs() < f64::from(TOLERANCE) / 100.0,
                    "seed {seed}: {s} vs {d}"
                );
            }
        }
    }

    #[test]
    fn a_short_diverged_or_different_run_is_rejected() {
        let host = Summary {
            rms_error: [HOST_RMS],
            max_error: [0.41],
            rms_error_tail: [HOST_TAIL_RMS],
            max_error_tail: [0.1],
            peak_u: [9.3],
            time_saturated: 0.0,
            deadzone_fraction: 0.1,
            supervisor_interventions: 0,
            projections: 0,
            steps: STEPS,
            diverged_at: None,
        };
        assert!(acceptable(&host));
        for bad in [
            Summary {
                steps: STEPS - 1,
                ..host
            },
            Summary {
                rms_error_tail: [f32::NAN],
                ..host
            },
            Summary {
                rms_error_tail: [HOST_TAIL_RMS + 1.5 * TOLERANCE],
                ..host
            },
            Summary {
                rms_error_tail: [HOST_TAIL_RMS - 1.5 * TOLERANCE],
                ..host
            },
            Summary {
                rms_error: [HOST_RMS + 1.5 * TOLERANCE],
                ..host
            },
        ] {
            assert!(!acceptable(&bad), "{bad:?}");
        }
    }
}
