//! The two-link robot of §7 (deadzone 0.01, seed 0, 20 s at 1 kHz) with its joint torques limited to 60 % of the
//! peak torque of the unlimited run, with and without telling the controller the limits (the saturation-aware
//! step of `nfcore::StepOptions`, each `Saturation` policy), then a sensor dropout held by each `Hold` rule.
//!
//! `cargo run --release -p nfbench --example saturation`

use nalgebra::{SMatrix, Vector2};
use nfcore::{Hold, Reference, Result, Saturation, StepOptions};
use nfpaper::robot::{self, RobotController};
use nfpaper::{Step, Summary, Tracker, run};
use nfplants::TwoLinkRobot;

/// The fraction of the unlimited peak torque the actuator delivers.
const FRACTION: f64 = 0.6;

/// How the loop drives the controller.
#[derive(Clone, Copy, Debug)]
enum Mode {
    /// The paper's step; the actuator limits `u` behind the controller's back (or not at all without limits).
    Unaware,
    /// The controller is given the limits, with this policy for a saturated channel.
    Aware(Saturation),
}

/// The robot controller behind an actuator with `limits`, and a sensor that drops out on `[from, to)` seconds.
struct Actuated {
    controller: RobotController<f64>,
    limits: Option<Vector2<f64>>,
    mode: Mode,
    dropout: Option<(f64, f64, Hold)>,
    t: f64,
    saturated_steps: u64,
}

impl Tracker<f64, 2, 2> for Actuated {
    fn track(
        &mut self,
        state: &SMatrix<f64, 2, 2>,
        target: &Reference<f64, nalgebra::U2, nalgebra::U2>,
        dt: f64,
    ) -> Result<Step<f64, 2>> {
        let missing = self.dropout.is_some_and(|(from, to, _)| self.t >= from && self.t < to);
        self.t += dt;
        let mut x = *state;
        if missing {
            x[(0, 0)] = f64::NAN;
        }
        let options = StepOptions {
            input_limits: match self.mode {
                Mode::Aware(_) => self.limits.as_ref(),
                Mode::Unaware => None,
            },
            saturation: match self.mode {
                Mode::Aware(policy) => policy,
                Mode::Unaware => Saturation::default(),
            },
            on_missing: self.dropout.map(|(_, _, hold)| hold),
        };
        let report = self.controller.step_with(&x, target, dt, &options)?;
        let mut step = Step::of(&report);
        // The actuator: whatever the controller asked, the plant gets at most the limit.
        if let Some(limits) = self.limits {
            let before = step.u;
            step.u = step.u.zip_map(&limits, |v, l| v.clamp(-l, l));
            self.saturated_steps += u64::from(before != step.u);
        }
        Ok(step)
    }

    fn norms(&self) -> [[f64; 3]; 2] {
        nfpaper::closed_loop::norms(self.controller.parameters())
    }
}

fn closed_loop(
    limits: Option<Vector2<f64>>,
    mode: Mode,
    dropout: Option<(f64, f64, Hold)>,
) -> Result<(Summary<f64, 2>, f64, nfcore::Counters)> {
    let mut actuated = Actuated {
        controller: robot::controller::<f64>(robot::DEADZONES[0], 0)?,
        limits,
        mode,
        dropout,
        t: 0.0,
        saturated_steps: 0,
    };
    let steps = (robot::DURATION / robot::DT).round() as u64;
    let summary = run(
        &mut actuated,
        &TwoLinkRobot::<f64>::default(),
        &TwoLinkRobot::<f64>::reference(),
        TwoLinkRobot::<f64>::initial_state(),
        robot::DT,
        steps,
        5.0,
        |_| {},
    )?;
    // Counted by the actuator, or by the controller when it limits u itself.
    let saturated = actuated.saturated_steps.max(actuated.controller.counters().saturated) as f64 / steps as f64;
    Ok((summary, saturated, actuated.controller.counters()))
}

fn row(name: &str, result: Result<(Summary<f64, 2>, f64, nfcore::Counters)>) {
    match result {
        Ok((s, saturated, counters)) => println!(
            "{name:<34} {:>9.5} {:>9.5} {:>9.5} {:>9.5} {:>9.5} {:>9.5} {:>7.1} {:>7.1} {:>6.1}% {:>6} {:>6} {:>8}",
            s.rms_error[0],
            s.rms_error[1],
            s.rms_error_tail[0],
            s.rms_error_tail[1],
            s.max_error[0],
            s.max_error[1],
            s.peak_u[0],
            s.peak_u[1],
            100.0 * saturated,
            counters.adaptations,
            counters.missing,
            counters.projections,
        ),
        Err(error) => println!("{name:<34} failed: {error}"),
    }
}

fn main() -> Result<()> {
    let (free, _, _) = closed_loop(None, Mode::Unaware, None)?;
    println!(
        "robot, deadzone {}, seed 0, {} s: unlimited peak torque ({:.1}, {:.1}) N m",
        robot::DEADZONES[0],
        robot::DURATION,
        free.peak_u[0],
        free.peak_u[1],
    );
    println!(
        "{:<34} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>7} {:>7} {:>7} {:>6} {:>6} {:>8}",
        "run",
        "rms e1",
        "rms e2",
        "last5 e1",
        "last5 e2",
        "max e1",
        "max e2",
        "peak u1",
        "peak u2",
        "sat",
        "adapt",
        "miss",
        "project"
    );
    row("unlimited", closed_loop(None, Mode::Unaware, None));
    for fraction in [FRACTION, 0.8] {
        let limits = Vector2::new(fraction * free.peak_u[0], fraction * free.peak_u[1]);
        let percent = 100.0 * fraction;
        row(
            &format!("{percent:.0} %, controller unaware"),
            closed_loop(Some(limits), Mode::Unaware, None),
        );
        for (name, policy) in [
            ("regressor only", Saturation::Regressor),
            ("pause channel", Saturation::PauseChannel),
            ("pause all", Saturation::PauseAll),
        ] {
            row(
                &format!("{percent:.0} %, aware: {name}"),
                closed_loop(Some(limits), Mode::Aware(policy), None),
            );
        }
    }
    // A sensor dropout of 0.2 s at t = 10 s (unlimited actuator).
    row(
        "dropout 10-10.2 s, hold last",
        closed_loop(None, Mode::Unaware, Some((10.0, 10.2, Hold::Last))),
    );
    row(
        "dropout 10-10.2 s, hold zero",
        closed_loop(None, Mode::Unaware, Some((10.0, 10.2, Hold::Zero))),
    );
    Ok(())
}
