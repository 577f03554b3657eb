use super::*;
use nfcore::design_file::DesignFile;

fn committed(name: &str) -> DesignFile {
    DesignFile::read(format!("{}/designs/{name}.toml", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

fn nfpaper_pendulum(seed: u64) -> nfpaper::pendulum::PendulumController<f64> {
    nfpaper::pendulum::controller(seed).unwrap()
}

fn nfpaper_robot(seed: u64) -> nfpaper::robot::RobotController<f64> {
    nfpaper::robot::controller(nfpaper::robot::DEADZONES[0], seed).unwrap()
}

#[test]
fn the_design_files_hold_nfpapers_controllers_of_seed_0() {
    // nfpaper stays the reference: the files (whoever wrote them) must hold its controllers exactly.
    assert_eq!(
        committed("pendulum"),
        DesignFile::of_controller(&nfpaper_pendulum(SEED))
    );
    assert_eq!(committed("robot"), DesignFile::of_controller(&nfpaper_robot(SEED)));
}

#[test]
fn the_fixed_size_data_builds_nfpapers_controllers_bit_for_bit() {
    let (pendulum, reference) = (designs::PENDULUM.controller::<f64>().unwrap(), nfpaper_pendulum(SEED));
    assert_eq!(pendulum.design(), reference.design());
    assert_eq!(pendulum.parameters(), reference.parameters());
    let (robot, reference) = (designs::ROBOT.controller::<f64>().unwrap(), nfpaper_robot(SEED));
    assert_eq!(robot.design(), reference.design());
    assert_eq!(robot.parameters(), reference.parameters());
}

#[test]
fn the_f32_runs_from_the_design_files_meet_their_bounds() {
    let (pendulum, _) = pendulum::<f32>(()).unwrap();
    assert!(PENDULUM.accepts(&pendulum), "{pendulum:?}");
    let (robot, cost) = robot::<f32>(()).unwrap();
    assert!(ROBOT.accepts(&robot), "{robot:?}");
    // The host's clock does not tick: every step is counted, at zero cost.
    assert_eq!(
        cost,
        Cost {
            steps: STEPS,
            ..Cost::default()
        }
    );
}

#[test]
fn the_bounds_hold_the_host_f64_runs() {
    let (pendulum, _) = pendulum_loop(&mut nfpaper_pendulum(SEED), ()).unwrap();
    let (robot, _) = robot_loop(&mut nfpaper_robot(SEED), ()).unwrap();
    let near = |found: &[f64], host: &[f32]| found.iter().zip(host).all(|(&f, &h)| (f - f64::from(h)).abs() < 1e-6);
    assert!(near(&pendulum.rms_error_tail, &PENDULUM.tail_rms) && near(&pendulum.rms_error, &PENDULUM.rms));
    assert!(
        near(&robot.rms_error_tail, &ROBOT.tail_rms) && near(&robot.rms_error, &ROBOT.rms),
        "{robot:?}"
    );
}

#[test]
fn f32_and_f64_agree_well_inside_the_tolerances() {
    // The margins the bounds rest on: 100 for the pendulum (seeds 0-4), 10 for the robot (seeds 0-2 here, in a debug
    // build; `cargo run --release -p nffirmware` prints seeds 0-4 and `scripts/firmware` writes them down).
    for seed in 0..5 {
        let reference = nfpaper_pendulum(seed);
        let mut single: PendulumController<f32> = DesignFile::of_controller(&reference).controller().unwrap();
        let (s, _) = pendulum_loop(&mut single, ()).unwrap();
        let (d, _) = pendulum_loop(&mut reference.clone(), ()).unwrap();
        let gap = (f64::from(s.rms_error_tail[0]) - d.rms_error_tail[0]).abs();
        let gap = gap.max((f64::from(s.rms_error[0]) - d.rms_error[0]).abs());
        assert!(
            gap < f64::from(PENDULUM.tolerance) / 100.0,
            "pendulum seed {seed}: {gap}"
        );
        if seed > 2 {
            continue;
        }
        let reference = nfpaper_robot(seed);
        let mut single: RobotController<f32> = DesignFile::of_controller(&reference).controller().unwrap();
        let (s, _) = robot_loop(&mut single, ()).unwrap();
        let (d, _) = robot_loop(&mut reference.clone(), ()).unwrap();
        for i in 0..2 {
            let gap = (f64::from(s.rms_error_tail[i]) - d.rms_error_tail[i]).abs();
            let gap = gap.max((f64::from(s.rms_error[i]) - d.rms_error[i]).abs());
            assert!(
                gap < f64::from(ROBOT.tolerance) / 10.0,
                "robot seed {seed} joint {i}: {gap}"
            );
        }
    }
}

#[test]
fn a_short_diverged_or_different_run_is_rejected() {
    let host = Summary {
        rms_error: ROBOT.rms,
        max_error: [1.5, 2.2],
        rms_error_tail: ROBOT.tail_rms,
        max_error_tail: [0.1; 2],
        peak_u: [257.0, 285.0],
        time_saturated: 0.0,
        deadzone_fraction: 0.5,
        supervisor_interventions: 0,
        projections: 0,
        steps: STEPS,
        diverged_at: None,
    };
    assert!(ROBOT.accepts(&host));
    let off = 1.5 * ROBOT.tolerance;
    for bad in [
        Summary {
            steps: STEPS - 1,
            ..host
        },
        Summary {
            rms_error_tail: [f32::NAN, host.rms_error_tail[1]],
            ..host
        },
        Summary {
            rms_error_tail: [host.rms_error_tail[0], host.rms_error_tail[1] + off],
            ..host
        },
        Summary {
            rms_error_tail: [host.rms_error_tail[0] - off, host.rms_error_tail[1]],
            ..host
        },
        Summary {
            rms_error: [host.rms_error[0], host.rms_error[1] - off],
            ..host
        },
    ] {
        assert!(!ROBOT.accepts(&bad), "{bad:?}");
    }
}

#[test]
fn the_cost_keeps_the_total_and_the_extremes() {
    let mut cost = Cost::default();
    for ticks in [7, 3, 9] {
        cost.add(ticks);
    }
    assert_eq!(
        cost,
        Cost {
            steps: 3,
            total: 19,
            max: 9,
            min: 3,
            longest: 2
        }
    );
}
