//! A controller in a `static`, stepped from a timer interrupt, without `unsafe`: a
//! `critical_section::Mutex<RefCell<Option<_>>>`, filled once at start-up.
//!
//! `main` builds the controller and moves it into the `static`; the interrupt handler borrows it inside a
//! critical section (on a single-core Cortex-M the `cortex-m` crate's `critical-section-single-core` feature
//! provides the implementation; on the host, `critical-section`'s `std` feature). The `static` lives in
//! `.data`, not `.bss`, because `None` is not all zero bytes (it is stored in a niche of the controller): for
//! this controller on `thumbv7em-none-eabihf` that is 992 B of RAM and the same again of flash for its initial
//! image (`llvm-nm -S` on a release build). The `firmware_loop` example's controller in `main`'s frame costs
//! neither (984 B of stack instead), so prefer that where the loop runs in `main`.
//!
//! ```sh
//! cargo run -q -p nfcore --example firmware_interrupt
//! ```

use core::cell::RefCell;

use critical_section::Mutex;
use nfcore::nalgebra::{ComplexField, Vector1, Vector2};
use nfcore::{Design, GridRuleBase, Membership, Reference, Shape};

/// The README's controller in `f32`: one subsystem of order 2, 5 labels on each of (y, ẏ), 25 rules.
type Tracker = nfcore::controller_type!(f32, subsystems = 1, order = 2, labels = [5, 5]);

/// The control period, s.
const DT: f32 = 1e-3;

/// The controller, shared between `main` (which fills it) and the timer interrupt (which steps it).
static CONTROLLER: Mutex<RefCell<Option<Tracker>>> = Mutex::new(RefCell::new(None));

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

/// The timer interrupt's body: one control step for tick `k` and the measured `(y, ẏ)`; 0 (the safe value)
/// before start-up or on a step error.
fn on_timer_tick(k: u32, y: f32, v: f32) -> f32 {
    let t = k as f32 * DT;
    // nalgebra's ComplexField: libm under `no_std`, so the handler compiles for a thumb target as it is.
    let (s, c) = ComplexField::sin_cos(t);
    let target = Reference {
        trajectory: Vector2::new(0.5 * s, 0.5 * c),
        feedforward: Vector1::new(-0.5 * s),
    };
    critical_section::with(|cs| {
        // `try_borrow_mut`: no panic path even if a handler were re-entered.
        let Ok(mut slot) = CONTROLLER.borrow(cs).try_borrow_mut() else {
            return 0.0;
        };
        match slot
            .as_mut()
            .map(|controller| controller.step(&Vector2::new(y, v), &target, DT))
        {
            Some(Ok(report)) => report.u[0],
            Some(Err(_)) | None => 0.0,
        }
    })
}

fn main() -> Result<(), nfcore::Error> {
    // Start-up: build (a bad design is reported here), then hand the controller to the interrupt.
    let controller = tracker()?;
    critical_section::with(|cs| CONTROLLER.borrow(cs).replace(Some(controller)));

    // On a board the timer calls `on_timer_tick`; here the host calls it 20 000 times, with a stand-in plant.
    let (mut y, mut v) = (0.2_f32, 0.0_f32);
    let mut error = 0.0_f32;
    for k in 0..20_000 {
        let u = on_timer_tick(k, y, v);
        error = y - 0.5 * (k as f32 * DT).sin();
        v += (-3.0 * y.sin() - 0.5 * v + (1.5 + 0.5 * y.cos()) * u) * DT;
        y += v * DT;
    }
    let steps = critical_section::with(|cs| CONTROLLER.borrow(cs).borrow().as_ref().map(|c| c.counters().steps));
    println!(
        "size_of::<Mutex<RefCell<Option<Tracker>>>>() = {} B on this target; {:?} steps; final e = {error:.5} rad",
        size_of::<Mutex<RefCell<Option<Tracker>>>>(),
        steps
    );
    Ok(())
}
