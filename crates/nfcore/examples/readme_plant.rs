//! The README's controller on the README's plant, on the host, with the crate's defaults.
//!
//! The plant `ÿ = −3 sin y − 0.5 ẏ + (1.5 + 0.5 cos y) u` (unknown to the controller) tracks `y_d = 0.5 sin t`
//! from `y(0) = 0.2` for 30 s at a 1 ms control period, integrated by RK4 with the control held over the period,
//! as the Python `neurofuzzy.simulate` does. Prints the RMS tracking error over the last 5 s, the figure the
//! README's Python example prints; the same controller built in Python gives the same number.
//!
//! ```sh
//! cargo run -q -p nfcore --example readme_plant
//! # The defaults compared: start the credits at ω_ii = 1 and/or adapt the spreads instead.
//! cargo run -q -p nfcore --example readme_plant -- --initial-credit 1 --adapt-spreads
//! ```

use std::process::ExitCode;

use nfcore::nalgebra::{Vector1, Vector2};
use nfcore::{Controller, Design, GridRuleBase, Membership, Reference, Settings, Shape};

/// One subsystem of order 2; its rule base has 5 labels on each of (y, ẏ): 10 labels, 25 rules.
type ReadmeController = nfcore::controller_type!(f64, subsystems = 1, order = 2, labels = [5, 5]);

const DT: f64 = 1e-3;
const STEPS: usize = 30_000;
/// The tail of the run the error is measured over, s.
const WINDOW: f64 = 5.0;

/// The plant's state derivative for the input `u`.
fn plant(x: Vector2<f64>, u: f64) -> Vector2<f64> {
    Vector2::new(x[1], -3.0 * x[0].sin() - 0.5 * x[1] + (1.5 + 0.5 * x[0].cos()) * u)
}

/// One RK4 step of length `dt` with `u` held (the order of operations of `neurofuzzy.plants.rk4_step`).
fn rk4(x: Vector2<f64>, u: f64, dt: f64) -> Vector2<f64> {
    let half = 0.5 * dt;
    let k1 = plant(x, u);
    let k2 = plant(x + k1 * half, u);
    let k3 = plant(x + k2 * half, u);
    let k4 = plant(x + k3 * dt, u);
    x + (k1 + (k2 + k3) * 2.0 + k4) * (dt / 6.0)
}

/// `y_d = 0.5 sin t` with its first and second derivatives.
fn reference(t: f64) -> Reference<f64, nfcore::nalgebra::U2, nfcore::nalgebra::U1> {
    let (s, c) = (t.sin(), t.cos());
    Reference {
        trajectory: Vector2::new(0.5 * s, 0.5 * c),
        feedforward: Vector1::new(-(0.5 * s)),
    }
}

/// The README's controller ("Use from Rust", the same lines).
fn controller() -> nfcore::Result<ReadmeController> {
    let labels: [Membership<f64>; 5] = Membership::evenly_spaced(-0.8, 0.8, Shape::TypeIII { b: 2.0 })?;
    Design::builder(
        GridRuleBase::new(&[0, 1], &[&labels, &labels])?, // 25 rules over (y, y')
        Vector2::new(4.0, 4.0),                           // error poles of s^2 + 4 s + 4
    )
    .q(1.0)
    .rho(0.5) // Riccati design (35); rho <= gamma* is Error::Infeasible, naming gamma*
    .gain_centres(20.0)
    .gain_spreads(5.0)
    .gain_credits(0.5)
    .bound_centres(15.0)
    .bound_spreads(6.0)
    .bound_credits(2.0)
    .deadzone(0.001)
    .controller()
}

/// The README's controller with the credits starting at `initial_credit` and/or the spreads adapted, instead
/// of the defaults: the same design rebuilt from its parts with [`Design::new`].
fn variant(initial_credit: Option<f64>, adapt_spreads: bool) -> nfcore::Result<ReadmeController> {
    let readme = controller()?;
    let design = readme.design();
    let (Some(rule_base), Some(riccati)) = (design.rule_base(0), design.riccati(0)) else {
        return Err(nfcore::Error::Inconsistent("the README's design has one subsystem"));
    };
    let settings = Settings {
        adapt_spreads: adapt_spreads || design.settings().adapt_spreads,
        ..design.settings()
    };
    let design = Design::new(
        Vector1::new(rule_base.clone()),
        design.shape(),
        *design.alpha(),
        Vector1::new(*riccati),
        design.gains().clone(),
        settings,
    )?;
    let mut parameters = readme.parameters().clone();
    if let (Some(credit), Some(diagonal)) = (initial_credit, parameters.credits_mut(0, 0)) {
        diagonal.fill(credit);
    }
    Controller::new(design, parameters)
}

/// The RMS error over the last [`WINDOW`] seconds of the closed loop.
fn run(controller: &mut ReadmeController) -> nfcore::Result<f64> {
    let mut x = Vector2::new(0.2, 0.0);
    let t_end = STEPS as f64 * DT;
    let (mut sum, mut count) = (0.0, 0usize);
    for k in 0..STEPS {
        let t = k as f64 * DT;
        let target = reference(t);
        let u = controller.step(&x, &target, DT)?.u[0];
        if t >= t_end - WINDOW {
            let e = x[0] - target.trajectory[0];
            sum += e * e;
            count += 1;
        }
        x = rk4(x, u, DT);
    }
    Ok((sum / count as f64).sqrt())
}

fn main() -> ExitCode {
    let mut initial_credit = None;
    let mut adapt_spreads = false;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--adapt-spreads" => adapt_spreads = true,
            "--initial-credit" => match args.next().and_then(|v| v.parse::<f64>().ok()) {
                Some(value) => initial_credit = Some(value),
                None => {
                    eprintln!("--initial-credit needs a number");
                    return ExitCode::FAILURE;
                }
            },
            other => {
                eprintln!("unknown argument {other:?}; allowed: --initial-credit <value>, --adapt-spreads");
                return ExitCode::FAILURE;
            }
        }
    }
    let built = if initial_credit.is_none() && !adapt_spreads {
        controller()
    } else {
        variant(initial_credit, adapt_spreads)
    };
    match built.and_then(|mut c| run(&mut c)) {
        Ok(rms) => {
            println!("rms_error_last_5s {rms}");
            ExitCode::SUCCESS
        }
        Err(error) => {
            eprintln!("error: {error}");
            ExitCode::FAILURE
        }
    }
}
