//! The two experiments of §7 on a Cortex-M (QEMU `lm3s6965evb` or `mps2-an386`), built from their design files:
//! prints the tracking errors and the instructions per controller step over semihosting and exits with status
//! 0 only if both runs meet their bounds ([`nffirmware::PENDULUM`], [`nffirmware::ROBOT`]). On the host the same
//! binary runs the loops in `f32` and in `f64` and prints both, with the controllers' sizes.
#![cfg_attr(target_os = "none", no_std, no_main)]

#[cfg(target_os = "none")]
mod target {
    use core::mem::size_of;
    use cortex_m::peripheral::{SYST, syst::SystClkSource};
    use cortex_m_rt::entry;
    use cortex_m_semihosting::{debug, hprintln};
    use nffirmware::{Bound, Clock, Cost, PendulumController, RobotController};
    use nfpaper::Summary;
    use panic_halt as _;

    /// SysTick, counting down from its 24-bit reload at the core clock; under `qemu-system-arm -icount shift=S`
    /// QEMU advances it by a fixed number of ticks per instruction.
    struct SysTick;

    const WRAP: u32 = 1 << 24;

    impl Clock for SysTick {
        fn now(&mut self) -> u32 {
            SYST::get_current()
        }
        fn since(&mut self, start: u32) -> u32 {
            start.wrapping_sub(SYST::get_current()) % WRAP
        }
    }

    /// Instructions in `delay(cycles)`: `cycles + 1` turns of a two-instruction loop (`subs`, `bne`).
    const CALIBRATION: u32 = 200_000;

    /// Ticks per [`CALIBRATION`] instructions, from two delay loops whose difference is exactly that many
    /// instructions, and the ticks of an empty interval (the clock's own reads).
    fn calibrate(clock: &mut SysTick) -> (u64, u64) {
        let start = clock.now();
        cortex_m::asm::delay(CALIBRATION / 2);
        let short = clock.since(start);
        let start = clock.now();
        cortex_m::asm::delay(CALIBRATION);
        let long = clock.since(start);
        let start = clock.now();
        let empty = clock.since(start);
        (u64::from(long.saturating_sub(short)), u64::from(empty))
    }

    /// Ticks as instructions: (ticks − the clock's own) × instructions per tick, rounded.
    fn instructions(ticks: u64, (per, empty): (u64, u64)) -> u64 {
        (ticks.saturating_sub(empty) * u64::from(CALIBRATION) + per / 2) / per.max(1)
    }

    /// Prints a run and its cost, one `key=value` record for `scripts/firmware`; whether it meets `bound`.
    fn report<const U: usize>(
        name: &str,
        result: nfcore::Result<(Summary<f32, U>, Cost)>,
        bound: &Bound<U>,
        calibration: (u64, u64),
    ) -> bool {
        match result {
            Ok((summary, cost)) => {
                let ok = bound.accepts(&summary);
                let mean = instructions(
                    cost.total,
                    (calibration.0 * cost.steps.max(1), calibration.1 * cost.steps),
                );
                for i in 0..U {
                    hprintln!(
                        "{} f32 output {}: RMS {} rad, max {} rad, last-5-s RMS {} rad (host {} +- {}), peak u {}",
                        name,
                        i,
                        summary.rms_error[i],
                        summary.max_error[i],
                        summary.rms_error_tail[i],
                        bound.tail_rms[i],
                        bound.tolerance,
                        summary.peak_u[i]
                    );
                    hprintln!(
                        "record {} output={} rms={} max={} tail_rms={}",
                        name,
                        i,
                        summary.rms_error[i],
                        summary.max_error[i],
                        summary.rms_error_tail[i]
                    );
                }
                hprintln!(
                    "record {} steps={} deadzone={} instructions_mean={} instructions_max={} instructions_min={} longest_step={} pass={}",
                    name,
                    summary.steps,
                    summary.deadzone_fraction,
                    mean,
                    instructions(u64::from(cost.max), calibration),
                    instructions(u64::from(cost.min), calibration),
                    cost.longest,
                    ok
                );
                hprintln!(
                    "{} f32: {} steps: {}",
                    name,
                    summary.steps,
                    if ok { "pass" } else { "FAIL" }
                );
                ok
            }
            Err(error) => {
                hprintln!("{} f32: {}: FAIL", name, error);
                false
            }
        }
    }

    #[entry]
    fn main() -> ! {
        let mut clock = SysTick;
        if let Some(mut peripherals) = cortex_m::Peripherals::take() {
            peripherals.SYST.set_clock_source(SystClkSource::Core);
            peripherals.SYST.set_reload(WRAP - 1);
            peripherals.SYST.clear_current();
            peripherals.SYST.enable_counter();
        }
        let calibration = calibrate(&mut clock);
        hprintln!(
            "record clock ticks_per_{}_instructions={} ticks_empty={}",
            CALIBRATION,
            calibration.0,
            calibration.1
        );
        hprintln!(
            "record size_of pendulum_f32={} pendulum_f64={} robot_f32={} robot_f64={}",
            size_of::<PendulumController<f32>>(),
            size_of::<PendulumController<f64>>(),
            size_of::<RobotController<f32>>(),
            size_of::<RobotController<f64>>()
        );
        let pendulum = report(
            "pendulum",
            nffirmware::pendulum::<f32>(SysTick),
            &nffirmware::PENDULUM,
            calibration,
        );
        let robot = report(
            "robot",
            nffirmware::robot::<f32>(SysTick),
            &nffirmware::ROBOT,
            calibration,
        );
        debug::exit(if pendulum && robot {
            debug::EXIT_SUCCESS
        } else {
            debug::EXIT_FAILURE
        });
        // Reached only without a debugger attached to take the exit.
        loop {
            cortex_m::asm::wfi();
        }
    }
}

#[cfg(not(target_os = "none"))]
mod host {
    //! On the host: the loops of the firmware in `f32` from the design files' path (nfpaper's controllers written
    //! to a file and read back) against nfpaper's own `f64` runs, seeds 0-4; or, with `--write-designs DIR`, the
    //! design files of seed 0.

    use core::mem::size_of;
    use nfcore::design_file::DesignFile;
    use nffirmware::{Bound, PendulumController, RobotController};
    use nfpaper::Summary;

    /// The largest f32-against-f64 differences over the seeds: (tail RMS, whole-run RMS), rad.
    #[derive(Default)]
    struct Largest {
        tail: f64,
        rms: f64,
    }

    /// Prints one seed's f32 and f64 figures; whether the f32 run meets `bound` (checked for seed 0 only).
    fn compare<const U: usize>(
        name: &str,
        seed: u64,
        single: &Summary<f32, U>,
        double: &Summary<f64, U>,
        bound: &Bound<U>,
        largest: &mut Largest,
    ) -> bool {
        let ok = seed != nffirmware::SEED || bound.accepts(single);
        for i in 0..U {
            let (ts, td) = (single.rms_error_tail[i], double.rms_error_tail[i]);
            let (rs, rd) = (single.rms_error[i], double.rms_error[i]);
            largest.tail = largest.tail.max((f64::from(ts) - td).abs());
            largest.rms = largest.rms.max((f64::from(rs) - rd).abs());
            if seed == nffirmware::SEED {
                println!("record host_{name} output={i} tail_rms_f32={ts} tail_rms_f64={td} rms_f32={rs} rms_f64={rd}");
            }
            println!(
                "{name} seed {seed} output {i}: last-5-s RMS f32 {ts:.9} f64 {td:.9} (difference {:+.2e}); RMS f32 {rs:.9} f64 {rd:.9} (difference {:+.2e}); max f32 {:.7} f64 {:.7}",
                f64::from(ts) - td,
                f64::from(rs) - rd,
                single.max_error[i],
                double.max_error[i],
            );
        }
        if seed == nffirmware::SEED {
            println!("{name} seed {seed}: {}", if ok { "pass" } else { "FAIL" });
        }
        ok
    }

    pub fn main() -> Result<(), String> {
        let args: Vec<String> = std::env::args().skip(1).collect();
        if let [flag, dir] = args.as_slice()
            && flag == "--write-designs"
        {
            return write_designs(dir);
        }
        if !args.is_empty() {
            return Err("usage: nffirmware [--write-designs DIR]".into());
        }
        for (name, bytes) in [
            ("PendulumController<f32>", size_of::<PendulumController<f32>>()),
            ("PendulumController<f64>", size_of::<PendulumController<f64>>()),
            ("RobotController<f32>", size_of::<RobotController<f32>>()),
            ("RobotController<f64>", size_of::<RobotController<f64>>()),
        ] {
            println!("record size_of type={name} bytes={bytes}");
        }
        let mut all = true;
        let error = |e: nfcore::Error| e.to_string();
        let mut largest = Largest::default();
        for seed in 0..5 {
            let mut double = nfpaper::pendulum::controller::<f64>(seed).map_err(error)?;
            let mut single: PendulumController<f32> = DesignFile::of_controller(&double)
                .controller()
                .map_err(|e| e.to_string())?;
            let (s, _) = nffirmware::pendulum_loop(&mut single, ()).map_err(error)?;
            let (d, _) = nffirmware::pendulum_loop(&mut double, ()).map_err(error)?;
            all &= compare("pendulum", seed, &s, &d, &nffirmware::PENDULUM, &mut largest);
        }
        println!(
            "record difference pendulum seeds=5 tail_rms={:.2e} rms={:.2e} tolerance={}",
            largest.tail,
            largest.rms,
            nffirmware::PENDULUM.tolerance
        );
        let mut largest = Largest::default();
        for seed in 0..5 {
            let mut double = nfpaper::robot::controller::<f64>(nfpaper::robot::DEADZONES[0], seed).map_err(error)?;
            let mut single: RobotController<f32> = DesignFile::of_controller(&double)
                .controller()
                .map_err(|e| e.to_string())?;
            let (s, _) = nffirmware::robot_loop(&mut single, ()).map_err(error)?;
            let (d, _) = nffirmware::robot_loop(&mut double, ()).map_err(error)?;
            all &= compare("robot", seed, &s, &d, &nffirmware::ROBOT, &mut largest);
        }
        println!(
            "record difference robot seeds=5 tail_rms={:.2e} rms={:.2e} tolerance={}",
            largest.tail,
            largest.rms,
            nffirmware::ROBOT.tolerance
        );
        if all {
            Ok(())
        } else {
            Err("a seed-0 run misses its bound".into())
        }
    }

    /// The design files of seed 0 from nfpaper: the pendulum, and the robot with d₀ = 0.01.
    fn write_designs(dir: &str) -> Result<(), String> {
        let pendulum = nfpaper::pendulum::controller::<f64>(nffirmware::SEED).map_err(|e| e.to_string())?;
        let robot = nfpaper::robot::controller::<f64>(nfpaper::robot::DEADZONES[0], nffirmware::SEED)
            .map_err(|e| e.to_string())?;
        for (name, file) in [
            ("pendulum", DesignFile::of_controller(&pendulum)),
            ("robot", DesignFile::of_controller(&robot)),
        ] {
            let path = format!("{dir}/{name}.toml");
            file.write(&path).map_err(|e| e.to_string())?;
            println!("wrote {path}");
        }
        Ok(())
    }
}

#[cfg(not(target_os = "none"))]
fn main() -> std::process::ExitCode {
    match host::main() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("nffirmware: {message}");
            std::process::ExitCode::FAILURE
        }
    }
}
