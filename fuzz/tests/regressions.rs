//! The fuzzing findings as regression tests: every reproducer kept in `fuzz/regressions/<target>/` replays
//! through its target (which asserts every invariant), and each finding also has a direct test of the property
//! on the public API. Runs on stable: `cargo test --manifest-path fuzz/Cargo.toml`.

use std::path::Path;

use nalgebra::{Const, Matrix3, Vector3};
use nfcore::{Error, riccati};
use nfcore_fuzz::targets;

/// Replays every file of `fuzz/regressions/<target>/`; returns how many there were.
fn replay(target: &str, run: fn(&[u8])) -> usize {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("regressions").join(target);
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return 0;
    };
    let mut count = 0;
    for entry in entries {
        let path = entry.expect("a directory entry").path();
        let data = std::fs::read(&path).expect("a readable reproducer");
        eprintln!("replaying {}", path.display());
        run(&data);
        count += 1;
    }
    count
}

#[test]
fn step_fixed_reproducers_replay_clean() {
    replay("step_fixed", targets::step_fixed);
}

#[test]
fn step_dynamic_reproducers_replay_clean() {
    replay("step_dynamic", targets::step_dynamic);
}

#[test]
fn design_reproducers_replay_clean() {
    replay("design", targets::design);
}

#[test]
fn riccati_reproducers_replay_clean() {
    assert!(replay("riccati", targets::riccati) >= 1);
}

#[test]
fn restore_reproducers_replay_clean() {
    replay("restore", targets::restore);
}

/// `s³ − 10²⁹ s² − 10²⁹ s − 10²⁹` has a root near +10²⁹: its companion matrix is not Hurwitz, and γ* must say
/// so rather than return a number (the Lyapunov iteration used to produce a positive definite X that does not
/// solve the equation).
#[test]
fn gamma_star_refuses_an_unstable_alpha_of_huge_coefficients() {
    let alpha = Vector3::repeat(-1.0006408691406249e29_f64);
    let a = riccati::companion(&alpha).unwrap();
    let b = riccati::input_vector(Const::<3>);
    let q = Matrix3::identity() * 1.75;
    assert_eq!(riccati::gamma_star(&a, &b, &q), Err(Error::NotHurwitz("a")));
    assert!(riccati::solve(&a, &b, &q, 1.0).is_err());
    // Large but stable, (s + 10⁶)(s + 2·10⁶)(s + 3·10⁶), is accepted.
    let stable = Vector3::new(6e18, 11e12, 6e6);
    assert!(riccati::gamma_star(&riccati::companion(&stable).unwrap(), &b, &q).is_ok());
}
