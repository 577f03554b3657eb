//! Closed loops in fixed sizes (no heap): the ideal case of Theorem 1 and a plant the fuzzy system only
//! approximates.

mod common;

use common::{labels, lyapunov_p};
use nalgebra::{Const, SMatrix, U1, U2, Vector1, Vector2};
use nfcore::{
    Bounds, Controller, Design, Gains, GridRuleBase, Parameters, Projection, Reference, Settings, Shape, Supervisor,
};

type Pendulumish = Controller<f64, U1, U2, U2, Const<10>, Const<25>>;

const ALPHA: [f64; 2] = [4.0, 4.0];
const GAINS: (f64, f64, f64) = (20.0, 5.0, 0.5);

fn design(deadzone: f64) -> Design<f64, U1, U2, U2, Const<10>, Const<25>> {
    let set = labels(0.4);
    let rb = GridRuleBase::new(&[0, 1], &[&set, &set]).unwrap();
    Design::new(
        Vector1::new(rb),
        Shape::TypeIII { b: 2.0 },
        SMatrix::<f64, 2, 1>::new(ALPHA[0], ALPHA[1]),
        Vector1::new(lyapunov_p(ALPHA, 1.0)),
        Gains {
            centres: Vector1::new(GAINS.0),
            spreads: Vector1::new(GAINS.1),
            credits: SMatrix::<f64, 1, 1>::new(GAINS.2),
        },
        Settings {
            bounds: Bounds {
                centres: 15.0,
                spreads: 6.0,
                credits: 2.0,
                boundary_layer: 0.05,
            },
            deadzone,
            supervisor: Supervisor::SymmetricPositiveDefinite { delta: 0.1 },
            projection: Projection::Componentwise,
            symmetric: false,
            adapt_spreads: true,
        },
    )
    .unwrap()
}

fn reference(t: f64) -> Reference<f64, U2, U1> {
    Reference {
        trajectory: SMatrix::<f64, 2, 1>::new(0.5 * t.sin(), 0.5 * t.cos()),
        feedforward: Vector1::new(-0.5 * t.sin()),
    }
}

/// Classic RK4 of `ẋ = (x2, f(x) + g(x) u)` over one period with `u` held.
fn rk4(x: Vector2<f64>, u: f64, dt: f64, mut accel: impl FnMut(Vector2<f64>, f64) -> f64) -> Vector2<f64> {
    let mut f = |x: Vector2<f64>| Vector2::new(x[1], accel(x, u));
    let k1 = f(x);
    let k2 = f(x + k1 * (dt / 2.0));
    let k3 = f(x + k2 * (dt / 2.0));
    let k4 = f(x + k3 * dt);
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0)
}

fn flat(theta: &Parameters<f64, U1, Const<25>>) -> Vec<f64> {
    theta
        .theta_c
        .iter()
        .chain(theta.theta_a.iter())
        .chain(theta.omega.iter())
        .copied()
        .collect()
}

/// Theorem 1 in the ideal case: a plant that the fuzzy system represents exactly (f = −f̂(θ*), g = Ĝ(θ*)) with
/// no disturbance. Outside the deadzone the full Lyapunov function W = ½eᵀPe + ½θ̃ᵀRθ̃ must not grow (up to
/// the discretisation error of the 1 ms Euler step), and the error must enter the deadzone.
#[test]
fn ideal_case_lyapunov_decreases_and_error_enters_deadzone() {
    let d0 = 0.02;
    let truth_design = design(d0);
    let m = 25;
    let theta_star = Parameters::<f64, U1, Const<25>>::from_slices(
        1,
        m,
        &(0..m).map(|j| 4.0 * ((j as f64) * 0.7).sin()).collect::<Vec<_>>(),
        &[0.5; 25],
        &[0.8; 25],
    )
    .unwrap();
    // The "plant" evaluates the fuzzy system at θ*: y'' = −f̂*(x) + Ĝ*(x) u.
    let mut truth = Controller::new(truth_design.clone(), theta_star.clone()).unwrap();
    let mut plant_terms = move |x: Vector2<f64>| {
        let strengths_only = Reference {
            trajectory: SMatrix::<f64, 2, 1>::new(x[0], x[1]),
            feedforward: Vector1::new(0.0),
        };
        // With e = 0 and y_d'' = 0, u = Ĝ⁻¹ f̂, so f̂ = Ĝ u and Ĝ = 1 + ω·a.
        let view = truth
            .cascade(&SMatrix::<f64, 2, 1>::new(x[0], x[1]), &strengths_only)
            .unwrap();
        let g = view.d[(0, 0)];
        (g * view.u[0], g)
    };

    let start = Parameters::<f64, U1, Const<25>>::from_slices(1, m, &[0.0; 25], &[0.0; 25], &[0.3; 25]).unwrap();
    let mut ctrl: Pendulumish = Controller::new(truth_design, start).unwrap();
    let p = lyapunov_p(ALPHA, 1.0);
    let weights: Vec<f64> = [1.0 / GAINS.0, 1.0 / GAINS.1, 1.0 / GAINS.2]
        .iter()
        .flat_map(|&w| std::iter::repeat_n(w, m))
        .collect();
    let star = flat(&theta_star);
    let lyapunov = |x: Vector2<f64>, t: f64, theta: &Parameters<f64, U1, Const<25>>| {
        let e = x - reference(t).trajectory.column(0);
        let tilde: f64 = flat(theta)
            .iter()
            .zip(&star)
            .zip(&weights)
            .map(|((a, b), w)| w * (a - b).powi(2))
            .sum();
        0.5 * e.dot(&(p * e)) + 0.5 * tilde
    };

    let dt = 1e-3;
    let mut x = Vector2::new(0.4, -0.3);
    let mut last = lyapunov(x, 0.0, ctrl.parameters());
    let first = last;
    let mut worst_rise: f64 = 0.0;
    let mut entered = None;
    for k in 0..40_000 {
        let t = k as f64 * dt;
        let report = ctrl
            .step(&SMatrix::<f64, 2, 1>::new(x[0], x[1]), &reference(t), dt)
            .unwrap();
        let (u, in_deadzone) = (report.u[0], report.in_deadzone);
        if in_deadzone && entered.is_none() {
            entered = Some(t);
        }
        x = rk4(x, u, dt, |x, u| {
            let (f_hat, g) = plant_terms(x);
            -f_hat + g * u
        });
        let now = lyapunov(x, t + dt, ctrl.parameters());
        if !in_deadzone {
            worst_rise = worst_rise.max((now - last) / last);
        }
        last = now;
    }
    assert!(entered.is_some(), "the error must enter the deadzone");
    // One Euler step of the parameters changes W by O(dt²) relative to its size.
    assert!(
        worst_rise < 1e-4,
        "W rose by {worst_rise:e} of itself in one step outside the deadzone"
    );
    // θ̃ need not vanish without persistent excitation, so W settles above zero; it never grows overall.
    assert!(last <= first, "W must not grow: {first} -> {last}");
    let e = x - reference(40.0).trajectory.column(0);
    let sigma = (p * e)[1];
    assert!(
        sigma.abs() <= 2.0 * d0,
        "the error must stay near the deadzone at the end: sigma = {sigma}"
    );
}

/// A plant outside the fuzzy system's class, with unknown f and g: adaptation must reduce the tracking error
/// well below what the same controller reaches frozen.
#[test]
fn adaptation_shrinks_the_error_compared_with_frozen() {
    let accel = |x: Vector2<f64>, u: f64| -3.0 * x[0].sin() - 0.5 * x[1] * x[1].abs() + (1.5 + 0.5 * x[0].cos()) * u;
    let rms = |frozen: bool| {
        let start = Parameters::<f64, U1, Const<25>>::from_slices(1, 25, &[0.0; 25], &[0.0; 25], &[0.5; 25]).unwrap();
        let mut ctrl: Pendulumish = Controller::new(design(0.001), start).unwrap();
        ctrl.freeze(frozen);
        let dt = 1e-3;
        let mut x = Vector2::new(0.2, 0.0);
        let mut sum = 0.0;
        let mut count = 0;
        for k in 0..30_000 {
            let t = k as f64 * dt;
            let r = reference(t);
            let u = ctrl.step(&SMatrix::<f64, 2, 1>::new(x[0], x[1]), &r, dt).unwrap().u[0];
            if t >= 20.0 {
                sum += (x[0] - r.trajectory[0]).powi(2);
                count += 1;
            }
            x = rk4(x, u, dt, accel);
        }
        (sum / count as f64).sqrt()
    };
    let (adaptive, frozen) = (rms(false), rms(true));
    assert!(adaptive < 0.5 * frozen, "adaptive {adaptive} vs frozen {frozen}");
}

/// The same loop in f32 follows the f64 loop to f32 precision over a short run.
#[test]
fn f32_and_f64_loops_agree() {
    fn run<T: nfcore::Real>() -> Vec<f64> {
        let set: Vec<_> = [-2.0, -1.0, 0.0, 1.0, 2.0]
            .iter()
            .map(|&k| {
                nfcore::Membership::lr(
                    T::lit(k * 0.4),
                    T::lit(0.4),
                    T::lit(0.4),
                    Shape::TypeIII { b: T::lit(2.0) },
                )
                .unwrap()
            })
            .collect();
        let rb = GridRuleBase::<T, U2, Const<10>, Const<25>>::new(&[0, 1], &[&set, &set]).unwrap();
        let p = lyapunov_p(ALPHA, 1.0).map(T::lit);
        let design = Design::new(
            Vector1::new(rb),
            Shape::TypeIII { b: T::lit(2.0) },
            SMatrix::<T, 2, 1>::new(T::lit(ALPHA[0]), T::lit(ALPHA[1])),
            Vector1::new(p),
            Gains {
                centres: Vector1::new(T::lit(GAINS.0)),
                spreads: Vector1::new(T::lit(GAINS.1)),
                credits: SMatrix::<T, 1, 1>::new(T::lit(GAINS.2)),
            },
            Settings {
                bounds: Bounds {
                    centres: T::lit(15.0),
                    spreads: T::lit(6.0),
                    credits: T::lit(2.0),
                    boundary_layer: T::lit(0.05),
                },
                deadzone: T::lit(0.001),
                supervisor: Supervisor::SymmetricPositiveDefinite { delta: T::lit(0.1) },
                projection: Projection::Componentwise,
                symmetric: false,
                adapt_spreads: true,
            },
        )
        .unwrap();
        let zeros = [T::zero(); 25];
        let start = Parameters::from_slices(1, 25, &zeros, &zeros, &[T::lit(0.5); 25]).unwrap();
        let mut ctrl = Controller::new(design, start).unwrap();
        let mut x = Vector2::new(0.2, 0.0);
        let mut out = Vec::new();
        for k in 0..2_000 {
            let t = k as f64 * 1e-3;
            let r = reference(t);
            let reference = Reference {
                trajectory: r.trajectory.map(T::lit),
                feedforward: r.feedforward.map(T::lit),
            };
            let state = SMatrix::<T, 2, 1>::new(T::lit(x[0]), T::lit(x[1]));
            let u = ctrl.step(&state, &reference, T::lit(1e-3)).unwrap().u[0].to_f64();
            out.push(u);
            x = rk4(x, u, 1e-3, |x, u| -3.0 * x[0].sin() + 1.5 * u);
        }
        out
    }
    let (single, double) = (run::<f32>(), run::<f64>());
    let scale = double.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let worst = single
        .iter()
        .zip(&double)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(worst < 1e-3 * scale, "f32 departs from f64 by {worst} (scale {scale})");
}
