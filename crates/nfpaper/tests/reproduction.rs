//! The pendulum experiment of §7 in f64 and f32: adaptation tracks, the frozen controller lets the pole fall.
//!
//! The bound: with f and g known exactly the slow error pole at −0.1 (α = (10, 100)) limits the last-5-s RMS
//! error to 0.027 rad; the adaptive controller, which must learn f and g from c_u(0) uniform in [−12, 12], lands
//! at 0.03-0.075 rad over 30 seeds (0.049-0.074 for seeds 0-4). 0.08 rad is the bound asserted.

use nfpaper::pendulum;

fn tail_rms<T: nfcore::Real>(seed: u64, frozen: bool) -> Option<f64> {
    let mut ctrl = pendulum::controller::<T>(seed).ok()?;
    ctrl.freeze(frozen);
    Some(pendulum::experiment(&mut ctrl).ok()?.rms_error_tail[0].to_f64())
}

#[test]
fn pendulum_tracks_with_adaptation_and_falls_without() {
    for seed in 0..3 {
        let adaptive = tail_rms::<f64>(seed, false).expect("the adaptive run completes");
        assert!(adaptive < 0.08, "seed {seed}: {adaptive}");
        // Frozen at its random initial rules the controller cannot hold the pole: it falls (or diverges).
        let frozen = tail_rms::<f64>(seed, true).unwrap_or(f64::INFINITY);
        assert!(frozen > 1.0, "seed {seed}: frozen {frozen}");
    }
}

#[test]
fn f32_run_tracks_like_f64() {
    let (single, double) = (tail_rms::<f32>(0, false).unwrap(), tail_rms::<f64>(0, false).unwrap());
    assert!((single - double).abs() < 1e-3, "f32 {single} vs f64 {double}");
}
