//! Runs both experiments of §7 in f64 for seeds 0-4 and prints the tail RMS errors.
//!
//! `cargo run --release -p nfpaper --example reproduce`

use nfpaper::{pendulum, robot};

fn main() -> Result<(), nfcore::Error> {
    for seed in 0..5 {
        let adaptive = pendulum::experiment(&mut pendulum::controller::<f64>(seed)?)?;
        let mut frozen = pendulum::controller::<f64>(seed)?;
        frozen.freeze(true);
        let fixed = pendulum::experiment(&mut frozen).map(|s| s.rms_error_tail[0]);
        println!(
            "pendulum seed {seed}: adaptive tail RMS {:.4} rad (max {:.3}, peak u {:.1}, deadzone {:.2}); frozen {fixed:?}",
            adaptive.rms_error_tail[0], adaptive.max_error[0], adaptive.peak_u[0], adaptive.deadzone_fraction,
        );
    }
    for seed in 0..5 {
        for d0 in robot::DEADZONES {
            let s = robot::experiment(&mut robot::controller::<f64>(d0, seed)?)?;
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
