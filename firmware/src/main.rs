//! The pendulum loop of §7 on a Cortex-M (QEMU `lm3s6965evb` or `mps2-an386`): prints the tracking error over
//! semihosting and exits with status 0 only if it meets [`nffirmware::acceptable`]. On the host the same
//! binary runs the loop in `f32` and in `f64` and prints both, with the controllers' sizes.
#![cfg_attr(target_os = "none", no_std, no_main)]

#[cfg(target_os = "none")]
mod target {
    use core::mem::size_of;
    use cortex_m_rt::entry;
    use cortex_m_semihosting::{debug, hprintln};
    use nfpaper::{pendulum::PendulumController, robot::RobotController};
    use panic_halt as _;

    #[entry]
    fn main() -> ! {
        let status = match nffirmware::pendulum::<f32>(nffirmware::SEED) {
            Ok(summary) => {
                let ok = nffirmware::acceptable(&summary);
                hprintln!(
                    "pendulum f32 seed {}: {} steps, RMS {} rad, max {} rad, last-5-s RMS {} rad (bound {} to {}), peak u {}, deadzone {}: {}",
                    nffirmware::SEED,
                    summary.steps,
                    summary.rms_error[0],
                    summary.max_error[0],
                    summary.rms_error_tail[0],
                    nffirmware::TAIL_RMS_BOUND.0,
                    nffirmware::TAIL_RMS_BOUND.1,
                    summary.peak_u[0],
                    summary.deadzone_fraction,
                    if ok { "pass" } else { "FAIL" }
                );
                if ok { debug::EXIT_SUCCESS } else { debug::EXIT_FAILURE }
            }
            Err(error) => {
                hprintln!("pendulum f32 seed {}: {}", nffirmware::SEED, error);
                debug::EXIT_FAILURE
            }
        };
        hprintln!(
            "size_of in bytes: PendulumController<f32> {}, <f64> {}; RobotController<f32> {}, <f64> {}",
            size_of::<PendulumController<f32>>(),
            size_of::<PendulumController<f64>>(),
            size_of::<RobotController<f32>>(),
            size_of::<RobotController<f64>>()
        );
        debug::exit(status);
        // Reached only without a debugger attached to take the exit.
        loop {
            cortex_m::asm::wfi();
        }
    }
}

#[cfg(not(target_os = "none"))]
fn main() -> std::process::ExitCode {
    use core::mem::size_of;
    use nfpaper::{pendulum::PendulumController, robot::RobotController};
    for (name, bytes) in [
        ("PendulumController<f32>", size_of::<PendulumController<f32>>()),
        ("PendulumController<f64>", size_of::<PendulumController<f64>>()),
        ("RobotController<f32>", size_of::<RobotController<f32>>()),
        ("RobotController<f64>", size_of::<RobotController<f64>>()),
    ] {
        println!("size_of::<{name}>() = {bytes} bytes");
    }
    let mut all = true;
    for seed in 0..5 {
        match (nffirmware::pendulum::<f32>(seed), nffirmware::pendulum::<f64>(seed)) {
            (Ok(single), Ok(double)) => {
                let ok = nffirmware::acceptable(&single);
                all &= ok || seed != nffirmware::SEED;
                println!(
                    "pendulum seed {seed}: last-5-s RMS f32 {:.9} f64 {:.9} (difference {:+.2e}); RMS f32 {:.9} f64 {:.9} (difference {:+.2e}); max f32 {:.5} f64 {:.5}{}",
                    single.rms_error_tail[0],
                    double.rms_error_tail[0],
                    f64::from(single.rms_error_tail[0]) - double.rms_error_tail[0],
                    single.rms_error[0],
                    double.rms_error[0],
                    f64::from(single.rms_error[0]) - double.rms_error[0],
                    single.max_error[0],
                    double.max_error[0],
                    if seed == nffirmware::SEED {
                        if ok { ": pass" } else { ": FAIL" }
                    } else {
                        ""
                    }
                );
            }
            (single, double) => {
                all = false;
                println!("pendulum seed {seed}: f32 {single:?}, f64 {double:?}");
            }
        }
    }
    if all {
        std::process::ExitCode::SUCCESS
    } else {
        std::process::ExitCode::FAILURE
    }
}
