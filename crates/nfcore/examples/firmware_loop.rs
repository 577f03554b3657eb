//! A firmware-shaped control loop: `f32`, fixed sizes, no heap, the controller owned by `main`'s stack frame.
//!
//! Everything between "start-up" and the end of the loop uses only `core` and nfcore without `alloc`, so it
//! carries over to a `#![no_std]` binary unchanged (build nfcore with `default-features = false`); the host
//! parts are the plant stand-in and the final `println!`. Owning the controller in `main` needs no `static`, no
//! `Option` and no `unsafe`: the controller occupies no `.data` or `.bss` at all, only `size_of::<Tracker>()`
//! bytes of the stack (printed below). For a controller stepped from an interrupt handler, see the
//! `firmware_interrupt` example.
//!
//! ```sh
//! cargo run -q -p nfcore --example firmware_loop
//! ```

use nfcore::nalgebra::{ComplexField, Vector1, Vector2};
use nfcore::{Design, GridRuleBase, Membership, Reference, Shape, Telemetry};

/// The README's controller in `f32`: one subsystem of order 2, 5 labels on each of (y, ẏ), 25 rules.
type Tracker = nfcore::controller_type!(f32, subsystems = 1, order = 2, labels = [5, 5]);

/// The control period, s.
const DT: f32 = 1e-3;
/// Telemetry records kept, the last ones (a ring buffer a debugger or a radio task drains).
const LOG: usize = 16;

/// The design, built once at start-up: a bad value is reported here, before the loop runs.
fn tracker() -> nfcore::Result<Tracker> {
    let labels: [Membership<f32>; 5] = Membership::evenly_spaced(-0.8, 0.8, Shape::TypeIII { b: 2.0 })?;
    Design::builder(GridRuleBase::new(&[0, 1], &[&labels, &labels])?, Vector2::new(4.0, 4.0))
        .q(1.0)
        .gain_centres(20.0)
        .gain_spreads(5.0)
        .gain_credits(0.5)
        .bound_centres(15.0)
        .bound_spreads(6.0)
        .bound_credits(2.0)
        .deadzone(0.001)
        .controller()
}

/// The control loop, `ticks` periods: only `core` and nfcore (the math through nalgebra's `ComplexField`, which
/// is libm under `no_std`), so this function compiles for `thumbv7em-none-eabihf` as it is. Returns the
/// number of steps that failed.
fn control_loop(controller: &mut Tracker, log: &mut [Telemetry<f32, 1, 2>; LOG], ticks: u32) -> u32 {
    let mut faults = 0;
    // The plant stand-in's state (on a board: the sensors).
    let (mut y, mut v) = (0.2_f32, 0.0_f32);
    for k in 0..ticks {
        let t = k as f32 * DT;
        let (s, c) = ComplexField::sin_cos(t);
        let target = Reference {
            trajectory: Vector2::new(0.5 * s, 0.5 * c),
            feedforward: Vector1::new(-0.5 * s),
        };
        let u = match controller.step(&Vector2::new(y, v), &target, DT) {
            Ok(report) => {
                // An owned copy: the controller is not borrowed past this statement.
                if let Some(entry) = log.get_mut(k as usize % LOG) {
                    *entry = report.telemetry();
                }
                report.u[0]
            }
            // A non-finite measurement or a singular Ĝ: hold the actuator at a safe value, keep looping.
            Err(_) => {
                faults += 1;
                0.0
            }
        };
        // Apply u for one period: here, integrate the stand-in plant ÿ = −3 sin y − 0.5 ẏ + (1.5 + 0.5 cos y) u.
        let (sin_y, cos_y) = ComplexField::sin_cos(y);
        v += (-3.0 * sin_y - 0.5 * v + (1.5 + 0.5 * cos_y) * u) * DT;
        y += v * DT;
    }
    faults
}

fn main() -> Result<(), nfcore::Error> {
    // Start-up: the controller and its log live in this frame for the whole run.
    let mut controller = tracker()?;
    let mut log = [Telemetry::<f32, 1, 2>::default(); LOG];
    // On a board the loop runs for ever; here 20 s at 1 kHz.
    const TICKS: u32 = 20_000;
    let faults = control_loop(&mut controller, &mut log, TICKS);

    let last = log[(TICKS as usize - 1) % LOG];
    let counters = controller.counters();
    println!(
        "size_of::<Tracker>() = {} B on this target; Telemetry<f32, 1, 2> = {} B",
        size_of::<Tracker>(),
        size_of::<Telemetry<f32, 1, 2>>()
    );
    println!(
        "last step: e = {:.5} rad, u = {:.4}, f_hat = {:.4}, G_hat = {:.4}, V = {:.3e}; \
         {} steps, {} adapted, {} faults",
        last.error[(0, 0)],
        last.u[0],
        last.f_hat[0],
        last.g_hat[(0, 0)],
        last.lyapunov,
        counters.steps,
        counters.adaptations,
        faults
    );
    let worst = log.iter().map(|entry| entry.error[(0, 0)].abs()).fold(0.0, f32::max);
    println!("largest |e| over the last {LOG} steps: {worst:.5} rad");
    Ok(())
}
