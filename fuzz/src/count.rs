//! The measured count of control steps: every call of `Controller::step` made by a target is counted, and the
//! totals are printed to stderr at most once a second (and at the first execution), as
//! `nfcore-fuzz: executions=E steps=S ok_steps=K`. libFuzzer ends a run with `exit`, so the last line printed is
//! a lower bound of the run's totals, short by at most one second of work.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

static EXECUTIONS: AtomicU64 = AtomicU64::new(0);
static STEPS: AtomicU64 = AtomicU64::new(0);
static OK_STEPS: AtomicU64 = AtomicU64::new(0);
static LAST_PRINT_MS: AtomicU64 = AtomicU64::new(0);
static START: OnceLock<Instant> = OnceLock::new();

/// Counts one call of `step`, and whether it returned `Ok`.
#[inline]
pub fn step(ok: bool) {
    STEPS.fetch_add(1, Ordering::Relaxed);
    if ok {
        OK_STEPS.fetch_add(1, Ordering::Relaxed);
    }
}

/// The totals so far: (executions, steps, steps that returned `Ok`).
pub fn totals() -> (u64, u64, u64) {
    (
        EXECUTIONS.load(Ordering::Relaxed),
        STEPS.load(Ordering::Relaxed),
        OK_STEPS.load(Ordering::Relaxed),
    )
}

/// Ends one execution of a target: counts it and prints the totals if a second has passed since the last print.
pub fn execution_done() {
    let executions = EXECUTIONS.fetch_add(1, Ordering::Relaxed) + 1;
    let start = START.get_or_init(Instant::now);
    let now = u64::try_from(start.elapsed().as_millis()).unwrap_or(u64::MAX);
    let last = LAST_PRINT_MS.load(Ordering::Relaxed);
    if (executions == 1 || now >= last + 1000)
        && LAST_PRINT_MS
            .compare_exchange(last, now.max(1), Ordering::Relaxed, Ordering::Relaxed)
            .is_ok()
    {
        let (_, steps, ok) = totals();
        eprintln!("nfcore-fuzz: executions={executions} steps={steps} ok_steps={ok}");
    }
}
