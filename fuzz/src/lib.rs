//! The fuzz harness of nfcore: structured inputs (`arbitrary`), the invariants every call must keep, and the
//! count of control steps executed.
//!
//! Each target in `fuzz_targets/` is one function of [`targets`] taking the raw bytes, so a reproducer file
//! replays the same way under libFuzzer and in `tests/regressions.rs` (stable `cargo test`).
//!
//! The invariants, asserted after every call:
//! - nothing panics (and libFuzzer's `-timeout` catches a hang, its malloc limit an unbounded allocation);
//! - every `Ok` result is finite, and every parameter lies in the box M widened by ε* (component-wise
//!   projection) or is finite (radial projection);
//! - every `Err` leaves the controller's observable state (parameters, counters, the freeze flag, the last
//!   control, the firing strengths) bit for bit as it was.

pub mod checks;
pub mod count;
pub mod num;
pub mod session;
pub mod spec;
pub mod targets;
