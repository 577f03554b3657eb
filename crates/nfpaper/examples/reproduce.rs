//! Runs both experiments of §7 in f64 for seeds 0-4 and prints the tail RMS errors.
//!
//! `cargo run --release -p nfpaper --example reproduce`

use nfpaper::{pendulum, robot, run};
use nfplants::{InvertedPendulum, TwoLinkRobot};

fn main() -> Result<(), nfcore::Error> {
    for seed in 0..5 {
        let mut ctrl = pendulum::controller::<f64>(seed)?;
        let plant = InvertedPendulum::default();
        let steps = (pendulum::DURATION / pendulum::DT).round() as u64;
        let adaptive = run(
            &mut ctrl,
            &plant,
            &InvertedPendulum::reference(),
            InvertedPendulum::initial_state(),
            pendulum::DT,
            steps,
            5.0,
            |_| {},
        )?;
        let mut frozen = pendulum::controller::<f64>(seed)?;
        frozen.freeze(true);
        let fixed = run(
            &mut frozen,
            &plant,
            &InvertedPendulum::reference(),
            InvertedPendulum::initial_state(),
            pendulum::DT,
            steps,
            5.0,
            |_| {},
        );
        println!(
            "pendulum seed {seed}: adaptive tail RMS {:.4} rad (max {:.3}, peak u {:.1}, deadzone {:.2}); frozen {:?}",
            adaptive.rms_error_tail[0],
            adaptive.max_error[0],
            adaptive.peak_u[0],
            adaptive.deadzone_fraction,
            fixed.map(|s| s.rms_error_tail[0])
        );
    }
    for seed in 0..5 {
        for d0 in robot::DEADZONES {
            let mut ctrl = robot::controller::<f64>(d0, seed)?;
            let plant = TwoLinkRobot::default();
            let steps = (robot::DURATION / robot::DT).round() as u64;
            let s = run(
                &mut ctrl,
                &plant,
                &TwoLinkRobot::reference(),
                TwoLinkRobot::initial_state(),
                robot::DT,
                steps,
                5.0,
                |_| {},
            )?;
            println!(
                "robot seed {seed} d0 {d0}: tail RMS {:.4} / {:.4} rad, peak u {:.0} / {:.0}, deadzone {:.2}, supervisor {}",
                s.rms_error_tail[0],
                s.rms_error_tail[1],
                s.peak_u[0],
                s.peak_u[1],
                s.deadzone_fraction,
                s.supervisor_interventions
            );
        }
    }
    Ok(())
}
