//! A hash of every control and of the final parameters of the 20 s runs of §7 (and of their radial, non-symmetric
//! and runtime-size variants), bit for bit: an optimisation of the step must leave it unchanged.
//!
//! `cargo run --release -p nfbench --example fingerprint`

use nalgebra::{DefaultAllocator, Dim, DimMul, Dyn};
use nfbench::{Instant, pendulum_instants, robot_instants, to_dyn_with};
use nfcore::dims::ControllerAllocator;
use nfcore::{Controller, Projection, Real};
use nfpaper::{pendulum, robot};

/// FNV-1a over the bits of every value.
struct Fnv(u64);

impl Fnv {
    fn add(&mut self, value: f64) {
        for byte in value.to_bits().to_le_bytes() {
            self.0 = (self.0 ^ u64::from(byte)).wrapping_mul(0x100_0000_01b3);
        }
    }
}

/// Steps through `instants` (the states of a recorded run) and hashes every output and the final parameters.
fn fingerprint<T, N, P, K, L, M>(mut ctrl: Controller<T, N, P, K, L, M>, instants: &[Instant]) -> u64
where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    for instant in instants {
        let (x, r) = instant.typed::<T, P, N>();
        match ctrl.step(&x, &r, T::lit(1e-3)) {
            Ok(report) => {
                report
                    .u
                    .iter()
                    .chain(report.sigma.iter())
                    .for_each(|v| h.add(v.to_f64()));
                h.add(report.lyapunov.to_f64());
                h.add(report.projected as f64);
                h.add(report.supervisor.raised as f64);
            }
            Err(_) => h.add(f64::NAN),
        }
    }
    let theta = ctrl.parameters();
    for v in theta
        .theta_c
        .iter()
        .chain(theta.theta_a.iter())
        .chain(theta.omega.iter())
    {
        h.add(v.to_f64());
    }
    h.0
}

fn variants<T, N, P, K, L, M>(name: &str, ctrl: Controller<T, N, P, K, L, M>, instants: &[Instant])
where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    let settings = ctrl.design().settings();
    let paper = to_dyn_with(&ctrl, settings).expect("design");
    let mut radial = settings;
    radial.projection = Projection::Radial;
    let radial = to_dyn_with(&ctrl, radial).expect("design");
    let mut plain = settings;
    plain.symmetric = false;
    plain.adapt_spreads = !settings.adapt_spreads;
    let plain = to_dyn_with(&ctrl, plain).expect("design");
    println!("{name} const  {:016x}", fingerprint(ctrl, instants));
    println!(
        "{name} dyn    {:016x}",
        fingerprint::<T, Dyn, Dyn, Dyn, Dyn, Dyn>(paper, instants)
    );
    println!(
        "{name} radial {:016x}",
        fingerprint::<T, Dyn, Dyn, Dyn, Dyn, Dyn>(radial, instants)
    );
    println!(
        "{name} plain  {:016x}",
        fingerprint::<T, Dyn, Dyn, Dyn, Dyn, Dyn>(plain, instants)
    );
}

fn main() -> nfcore::Result<()> {
    let pend = pendulum_instants(0, 1)?;
    variants("pendulum f64", pendulum::controller::<f64>(0)?, &pend);
    variants("pendulum f32", pendulum::controller::<f32>(0)?, &pend);
    for d0 in robot::DEADZONES {
        let rob = robot_instants(d0, 0, 1)?;
        variants(&format!("robot {d0} f64"), robot::controller::<f64>(d0, 0)?, &rob);
        variants(
            &format!("robot {d0} f32"),
            robot::controller::<f32>(d0 as f32, 0)?,
            &rob,
        );
    }
    Ok(())
}
