//! The loop with runtime-sized controllers and with faults: the Dyn controller reproduces the fixed-size run bit
//! for bit, and the faults act as specified.

use nalgebra::Dyn;
use nfpaper::faults::{FaultChannel, Faults};
use nfpaper::runtime::{DynController, Runtime};
use nfpaper::{Horizon, Ideal, Plants, Summary, pendulum, robot, run_with};
use nfplants::{InvertedPendulum, Perturb, TwoLinkRobot};

fn horizon(seconds: f64) -> Horizon<f64> {
    Horizon {
        dt: 1e-3,
        steps: nfpaper::steps(seconds, 1e-3),
        window: nfpaper::WINDOW,
    }
}

fn pendulum_dyn(seed: u64) -> DynController<f64> {
    pendulum::controller_in::<f64, Dyn, Dyn, Dyn, Dyn, Dyn>(pendulum::DEADZONE, seed).unwrap()
}

#[test]
fn runtime_sizes_reproduce_the_fixed_size_runs_bit_for_bit() {
    let fixed = pendulum::experiment(&mut pendulum::controller::<f64>(1).unwrap()).unwrap();
    let mut dynamic = pendulum_dyn(1);
    let plant = InvertedPendulum::default();
    let outcome = run_with::<_, _, _, _, _, 2, 1, 2>(
        &mut Runtime::new(&mut dynamic),
        Plants {
            plant: &plant,
            payload: None,
        },
        &InvertedPendulum::reference(),
        InvertedPendulum::initial_state(),
        horizon(pendulum::DURATION),
        &mut Ideal,
        |_, _| {},
    );
    assert_eq!(outcome.stop, None);
    assert_eq!(outcome.summary, fixed);

    let fixed = robot::experiment(&mut robot::controller::<f64>(0.01, 0).unwrap()).unwrap();
    let mut dynamic = robot::controller_in::<f64, Dyn, Dyn, Dyn, Dyn, Dyn>(0.01, 0).unwrap();
    let plant = TwoLinkRobot::default();
    let outcome = run_with::<_, _, _, _, _, 4, 2, 2>(
        &mut Runtime::new(&mut dynamic),
        Plants {
            plant: &plant,
            payload: None,
        },
        &TwoLinkRobot::reference(),
        TwoLinkRobot::initial_state(),
        horizon(robot::DURATION),
        &mut Ideal,
        |_, _| {},
    );
    assert_eq!(outcome.summary, fixed);
}

fn faulty_pendulum(faults: Faults<f64>, seconds: f64) -> Summary<f64, 1> {
    let plant = InvertedPendulum::default();
    let loaded = faults
        .payload
        .map(|(t, factor)| (t, plant.with_payload(factor).unwrap()));
    let mut channel = FaultChannel::new(faults, 2, 1, 1e-3, 3).unwrap();
    let mut controller = pendulum::controller::<f64>(0).unwrap();
    let outcome = run_with(
        &mut controller,
        Plants {
            plant: &plant,
            payload: loaded.as_ref().map(|(t, p)| (*t, p)),
        },
        &InvertedPendulum::reference(),
        InvertedPendulum::initial_state(),
        horizon(seconds),
        &mut channel,
        |_, _| {},
    );
    outcome.summary
}

#[test]
fn no_faults_is_the_ideal_loop() {
    let ideal = pendulum::experiment(&mut pendulum::controller::<f64>(0).unwrap()).unwrap();
    assert_eq!(faulty_pendulum(Faults::default(), pendulum::DURATION), ideal);
}

#[test]
fn saturation_caps_the_applied_input_and_is_timed() {
    let free = faulty_pendulum(Faults::default(), 5.0);
    let bound = 0.5 * free.peak_u[0];
    let mut applied_peak: f64 = 0.0;
    let plant = InvertedPendulum::default();
    let mut channel = FaultChannel::new(
        Faults {
            u_max: vec![bound],
            ..Default::default()
        },
        2,
        1,
        1e-3,
        0,
    )
    .unwrap();
    let outcome = run_with(
        &mut pendulum::controller::<f64>(0).unwrap(),
        Plants {
            plant: &plant,
            payload: None,
        },
        &InvertedPendulum::reference(),
        InvertedPendulum::initial_state(),
        horizon(5.0),
        &mut channel,
        |sample, _| applied_peak = applied_peak.max(sample.applied[0].abs()),
    );
    assert!(applied_peak <= bound, "{applied_peak} > {bound}");
    assert!(outcome.summary.time_saturated > 0.0);
    assert_eq!(free.time_saturated, 0.0);
}

#[test]
fn dropouts_hold_the_last_measurement() {
    let plant = InvertedPendulum::default();
    let mut channel = FaultChannel::new(
        Faults {
            dropouts: vec![(1.0, 1.2)],
            ..Default::default()
        },
        2,
        1,
        1e-3,
        0,
    )
    .unwrap();
    let mut missing = 0;
    let outcome = run_with(
        &mut pendulum::controller::<f64>(0).unwrap(),
        Plants {
            plant: &plant,
            payload: None,
        },
        &InvertedPendulum::reference(),
        InvertedPendulum::initial_state(),
        horizon(3.0),
        &mut channel,
        |sample, _| missing += usize::from(sample.measured[0].is_nan()),
    );
    assert_eq!(outcome.stop, None);
    // [1.0, 1.2) at 1 ms: 200 steps, give or take the rounding of k·dt at the ends.
    assert!((199..=201).contains(&missing), "{missing}");
    assert!(outcome.summary.rms_error[0].is_finite());
}

#[test]
fn a_heavier_pole_changes_the_run_from_the_payload_step_on() {
    let ideal = faulty_pendulum(Faults::default(), 4.0);
    let late = faulty_pendulum(
        Faults {
            payload: Some((10.0, 3.0)),
            ..Default::default()
        },
        4.0,
    );
    assert_eq!(late, ideal);
    let early = faulty_pendulum(
        Faults {
            payload: Some((2.0, 3.0)),
            ..Default::default()
        },
        4.0,
    );
    assert_ne!(early.rms_error, ideal.rms_error);
}

#[test]
fn a_diverging_run_stops_with_the_step() {
    // With the input delayed by 0.3 s the pendulum falls and the loop stops, or tracks badly; either way the
    // statistics stay finite over the steps taken.
    let plant = InvertedPendulum::default();
    let mut channel = FaultChannel::new(
        Faults {
            delay: 300,
            ..Default::default()
        },
        2,
        1,
        1e-3,
        0,
    )
    .unwrap();
    let outcome = run_with(
        &mut pendulum::controller::<f64>(0).unwrap(),
        Plants {
            plant: &plant,
            payload: None,
        },
        &InvertedPendulum::reference(),
        InvertedPendulum::initial_state(),
        horizon(20.0),
        &mut channel,
        |_, _| {},
    );
    let ideal = faulty_pendulum(Faults::default(), 20.0);
    assert!(outcome.summary.rms_error[0] > 2.0 * ideal.rms_error[0]);
    if let Some((k, _)) = outcome.stop {
        assert_eq!(outcome.summary.steps, k);
        assert_eq!(outcome.summary.diverged_at, Some(k as f64 * 1e-3));
    }
}
