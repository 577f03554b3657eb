//! A fuzzed session on one controller: steps with arbitrary measurements, references and dt, closed-loop runs
//! against a small plant (many steps per input), freeze toggles, parameter and counter writes and restores,
//! interleaved; the invariants are checked after every call.

use arbitrary::Arbitrary;
use nalgebra::{DefaultAllocator, Dim, DimMul, OMatrix, OVector, U1};
use nfcore::dims::ControllerAllocator;
use nfcore::{Controller, Counters, Hold, Parameters, Projection, Real, Reference, Saturation, StepOptions};

use crate::count;
use crate::num::{Num, cycle};

/// How a value of a parameter write is chosen.
#[derive(Arbitrary, Clone, Copy, Debug, PartialEq)]
pub enum ParameterValue {
    /// A fuzzed value.
    Value(Num),
    /// The widened bound `±(M + ε*)` moved by `k` units in the last place (outside for k > 0).
    Edge(bool, i8),
}

/// Fuzzed options of a step (`step_with`): input limits, the saturation policy, and what a NaN measurement
/// means.
#[derive(Arbitrary, Clone, Debug, PartialEq)]
pub struct Options {
    /// The input limits `u_max,i` (cycling; hostile values included), or none.
    pub limits: Option<Vec<Num>>,
    /// The saturation policy (mod 3).
    pub saturation: u8,
    /// `Some(zero)`: a NaN in x is a missing measurement, held at 0 (`true`) or at the last control.
    pub on_missing: Option<bool>,
}

fn saturation(k: u8) -> Saturation {
    match k % 3 {
        0 => Saturation::Regressor,
        1 => Saturation::PauseChannel,
        _ => Saturation::PauseAll,
    }
}

fn hold(zero: bool) -> Hold {
    if zero { Hold::Zero } else { Hold::Last }
}

/// A closed-loop run: the plant `y_i^(p) = drift · sin(y_i) + Σ_j g_ij u_j` (g = I + the fuzzed coupling)
/// tracking `y_id = amplitude · sin(frequency · t + i)`, Euler-integrated at `dt`, with measurement noise and
/// one optional spike added to the measurement.
#[derive(Arbitrary, Clone, Debug, PartialEq)]
pub struct Run {
    /// Steps, 1 to 2048.
    pub steps: u16,
    /// The control period.
    pub dt: Num,
    /// The reference amplitude.
    pub amplitude: Num,
    /// The reference frequency.
    pub frequency: Num,
    /// Added to g = I, row-major, cycling.
    pub coupling: Vec<Num>,
    /// The plant's drift coefficient.
    pub drift: Num,
    /// The measurement noise amplitude (uniform).
    pub noise: Num,
    /// The noise generator's seed.
    pub seed: u32,
    /// At step `.0 mod steps`, state entry `.1` is replaced by `.2`.
    pub spike: Option<(u16, u8, Num)>,
    /// The same input limit on every channel, and the saturation policy (`step_with`).
    pub limit: Option<(Num, u8)>,
    /// Steps `.0` to `.0 + .1` (mod steps) have no measurement: NaN in x, held by `.2` (`step_with`).
    pub dropout: Option<(u16, u8, bool)>,
}

/// One call on the controller.
#[derive(Arbitrary, Clone, Debug, PartialEq)]
pub enum Op {
    /// `step(x, reference, dt)` with values cycling through the lists; `resize` gives runtime sizes a wrong
    /// shape (rows, columns) where the sizes are not fixed.
    Step {
        /// x, column-major.
        x: Vec<Num>,
        /// The trajectory, column-major.
        trajectory: Vec<Num>,
        /// The feedforward.
        feedforward: Vec<Num>,
        /// dt.
        dt: Num,
        /// A wrong runtime shape (added to rows, columns of x).
        resize: Option<(u8, u8)>,
        /// `step_with` these options rather than `step`.
        options: Option<Options>,
    },
    /// `missing_step(hold)`, holding at 0 (`true`) or at the last control.
    Missing(bool),
    /// A closed-loop run.
    Run(Run),
    /// `evaluate(x, reference)`.
    Evaluate {
        /// x.
        x: Vec<Num>,
        /// The trajectory.
        trajectory: Vec<Num>,
        /// The feedforward.
        feedforward: Vec<Num>,
    },
    /// `freeze(bool)`.
    Freeze(bool),
    /// `set_parameters` with values from the list (cycling), optionally of the wrong rule count.
    SetParameters(Vec<ParameterValue>, bool),
    /// `set_counters`.
    SetCounters([u64; 5]),
    /// `reset_counters`.
    ResetCounters,
    /// A checkpoint round trip: a new controller from the design, the parameters and the counters must accept
    /// them, and then behave bit for bit as this one.
    Restore,
    /// `implication_locations(i, out)`.
    Locations(u8),
}

/// The observable state of a controller, as bits.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Snapshot {
    bits: Vec<u64>,
    counters: Counters,
    frozen: bool,
}

fn bits<T: Real>(v: T) -> u64 {
    v.to_f64().to_bits()
}

impl Snapshot {
    /// Overwrites `self` with the state of `c` (reusing the buffer: no allocation once warm).
    pub fn take<T, N, P, K, L, M>(&mut self, c: &Controller<T, N, P, K, L, M>)
    where
        T: Real,
        N: DimMul<N>,
        P: Dim,
        K: Dim,
        L: Dim,
        M: Dim,
        DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
    {
        self.bits.clear();
        let p = c.parameters();
        self.bits.extend(p.theta_c.iter().map(|&v| bits(v)));
        self.bits.extend(p.theta_a.iter().map(|&v| bits(v)));
        self.bits.extend(p.omega.iter().map(|&v| bits(v)));
        self.bits.extend(c.control().iter().map(|&v| bits(v)));
        for i in 0..c.design().subsystems() {
            self.bits.extend(c.strengths(i).unwrap_or(&[]).iter().map(|&v| bits(v)));
        }
        self.counters = c.counters();
        self.frozen = c.frozen();
    }
}

/// Runs `ops` on `c`, then the closed-loop run `last` with at least 512 steps, checking every invariant;
/// `budget` caps the steps of this session.
pub fn run<T, N, P, K, L, M>(c: &mut Controller<T, N, P, K, L, M>, ops: &[Op], last: &Run, budget: usize)
where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    let mut session = Session {
        before: Snapshot::default(),
        after: Snapshot::default(),
        budget,
    };
    for op in ops {
        if session.budget == 0 {
            break;
        }
        session.apply(c, op);
    }
    let last = Run {
        steps: last.steps.max(512),
        ..last.clone()
    };
    session.closed_loop(c, &last);
}

struct Session {
    before: Snapshot,
    after: Snapshot,
    budget: usize,
}

impl Session {
    fn apply<T, N, P, K, L, M>(&mut self, c: &mut Controller<T, N, P, K, L, M>, op: &Op)
    where
        T: Real,
        N: DimMul<N>,
        P: Dim,
        K: Dim,
        L: Dim,
        M: Dim,
        DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
    {
        let (n, p) = (c.design().subsystems(), c.design().order());
        match op {
            Op::Step {
                x,
                trajectory,
                feedforward,
                dt,
                resize,
                options,
            } => {
                let (rows, cols) = match resize {
                    Some((r, k)) if P::try_to_usize().is_none() && N::try_to_usize().is_none() => {
                        (p + usize::from(*r % 3), n + usize::from(*k % 3))
                    }
                    _ => (p, n),
                };
                let x = matrix::<T, P, N>(rows, cols, x);
                let reference = Reference {
                    trajectory: matrix::<T, P, N>(rows, cols, trajectory),
                    feedforward: matrix::<T, N, U1>(cols, 1, feedforward),
                };
                let limits = options
                    .as_ref()
                    .and_then(|o| o.limits.as_ref())
                    .map(|l| matrix::<T, N, U1>(cols, 1, l));
                let step_options = StepOptions {
                    input_limits: limits.as_ref(),
                    saturation: options
                        .as_ref()
                        .map_or(Saturation::default(), |o| saturation(o.saturation)),
                    on_missing: options.as_ref().and_then(|o| o.on_missing).map(hold),
                };
                self.step(
                    c,
                    &x,
                    &reference,
                    T::lit(dt.get()),
                    options.is_some().then_some(&step_options),
                );
            }
            Op::Missing(zero) => self.missing(c, *zero),
            Op::Run(run) => self.closed_loop(c, run),
            Op::Evaluate {
                x,
                trajectory,
                feedforward,
            } => {
                let x = matrix::<T, P, N>(p, n, x);
                let reference = Reference {
                    trajectory: matrix::<T, P, N>(p, n, trajectory),
                    feedforward: matrix::<T, N, U1>(n, 1, feedforward),
                };
                self.before.take(c);
                match c.evaluate(&x, &reference) {
                    Ok(u) => assert!(u.iter().all(|v| v.is_finite()), "evaluate: Ok with a non-finite u"),
                    Err(e) => self.unchanged(c, "evaluate", e),
                }
                assert_eq!(c.counters(), self.before.counters, "evaluate changed the counters");
            }
            Op::Freeze(frozen) => {
                c.freeze(*frozen);
                assert_eq!(c.frozen(), *frozen);
            }
            Op::SetParameters(values, wrong_rules) => self.set_parameters(c, values, *wrong_rules),
            Op::SetCounters(v) => {
                // Every total the fuzzed values name; any others keep their value.
                let mut counters = c.counters();
                counters.steps = v[0];
                counters.adaptations = v[1];
                counters.deadzone = v[2];
                counters.supervisor_interventions = v[3];
                counters.projections = v[4];
                c.set_counters(counters);
                assert_eq!(c.counters(), counters);
            }
            Op::ResetCounters => {
                c.reset_counters();
                assert_eq!(c.counters(), Counters::default());
            }
            Op::Restore => self.restore(c),
            Op::Locations(i) => {
                let i = usize::from(*i) % (n + 1);
                let mut out = vec![T::zero(); c.design().rules()];
                self.before.take(c);
                match c.implication_locations(i, &mut out) {
                    Ok(()) => assert!(out.iter().all(|v| v.is_finite()), "implication_locations: non-finite"),
                    Err(e) => self.unchanged(c, "implication_locations", e),
                }
            }
        }
    }

    /// One `step`, with every invariant.
    fn step<T, N, P, K, L, M>(
        &mut self,
        c: &mut Controller<T, N, P, K, L, M>,
        x: &OMatrix<T, P, N>,
        reference: &Reference<T, P, N>,
        dt: T,
        options: Option<&StepOptions<'_, T, N>>,
    ) -> bool
    where
        T: Real,
        N: DimMul<N>,
        P: Dim,
        K: Dim,
        L: Dim,
        M: Dim,
        DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
    {
        self.budget = self.budget.saturating_sub(1);
        self.before.take(c);
        let before = self.before.counters;
        let frozen = c.frozen();
        let c_subsystems = c.design().subsystems();
        let parameter_count = c.design().rules() * (2 * c_subsystems + c_subsystems.pow(2));
        let result = match options {
            Some(options) => c.step_with(x, reference, dt, options),
            None => c.step(x, reference, dt),
        };
        count::step(result.is_ok());
        match result {
            Ok(report) => {
                assert!(
                    report.u.iter().all(|v| v.is_finite()),
                    "step: Ok with a non-finite u {:?}",
                    report.u
                );
                assert!(
                    report.sigma.iter().all(|v| v.is_finite()),
                    "step: Ok with a non-finite sigma"
                );
                assert!(report.lyapunov.is_finite(), "step: Ok with a non-finite V");
                // Component-wise: components; radial: also one per subsystem whose factor acted.
                let most = parameter_count + c_subsystems;
                assert!(
                    report.projected <= most,
                    "step: {} projections, more than {most}",
                    report.projected
                );
                let (adapted, in_deadzone, intervened) =
                    (report.adapted, report.in_deadzone, report.supervisor.intervened());
                let (saturated, measured) = (report.saturated, report.measured);
                assert!(saturated <= c_subsystems, "step: more saturated channels than inputs");
                if let Some(limits) = options.and_then(|o| o.input_limits) {
                    for (u, l) in report.u.iter().zip(limits.iter()) {
                        assert!(u.abs() <= *l, "step_with: |u| = {u:?} above its limit {l:?}");
                    }
                }
                assert!(measured || !adapted, "step: adapted without a measurement");
                assert!(
                    !(adapted && (frozen || in_deadzone)),
                    "step: adapted while frozen or in the deadzone"
                );
                let projected = report.projected as u64;
                in_box(c);
                let after = c.counters();
                let expected = Counters {
                    steps: before.steps.saturating_add(1),
                    adaptations: before.adaptations.saturating_add(u64::from(adapted)),
                    deadzone: before.deadzone.saturating_add(u64::from(in_deadzone)),
                    supervisor_interventions: before.supervisor_interventions.saturating_add(u64::from(intervened)),
                    projections: before.projections.saturating_add(projected),
                    saturated: before.saturated.saturating_add(u64::from(saturated > 0)),
                    missing: before.missing.saturating_add(u64::from(!measured)),
                };
                assert_eq!(after, expected, "step: the counters");
                if !adapted {
                    // The parameters come first in the snapshot: they must not have moved.
                    self.after.take(c);
                    let len = parameter_count;
                    assert_eq!(
                        self.before.bits[..len],
                        self.after.bits[..len],
                        "step: parameters moved"
                    );
                }
                true
            }
            Err(e) => {
                self.unchanged(c, "step", e);
                false
            }
        }
    }

    /// Asserts that a call that failed with `e` left `c` as it was before it.
    fn unchanged<T, N, P, K, L, M>(&mut self, c: &Controller<T, N, P, K, L, M>, call: &str, e: nfcore::Error)
    where
        T: Real,
        N: DimMul<N>,
        P: Dim,
        K: Dim,
        L: Dim,
        M: Dim,
        DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
    {
        // The message must render (and name something).
        assert!(!e.to_string().is_empty());
        self.after.take(c);
        assert!(
            self.before == self.after,
            "{call} returned Err({e}) but changed the controller's state"
        );
    }

    fn closed_loop<T, N, P, K, L, M>(&mut self, c: &mut Controller<T, N, P, K, L, M>, run: &Run)
    where
        T: Real,
        N: DimMul<N>,
        P: Dim,
        K: Dim,
        L: Dim,
        M: Dim,
        DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
    {
        let (n, p) = (c.design().subsystems(), c.design().order());
        let steps = (usize::from(run.steps) % 2048 + 1).min(self.budget);
        if steps == 0 {
            return;
        }
        let dt = run.dt.pos();
        let (amplitude, frequency) = (run.amplitude.get(), run.frequency.get());
        let g: Vec<f64> = (0..n * n)
            .map(|k| f64::from(u8::from(k / n == k % n)) + cycle(&run.coupling, k))
            .collect();
        let (drift, noise) = (run.drift.get(), run.noise.get());
        let mut rng = u64::from(run.seed) | 1;
        let mut state = vec![0.0_f64; n * p];
        let mut x = OMatrix::<T, P, N>::zeros_generic(P::from_usize(p), N::from_usize(n));
        let mut reference = Reference {
            trajectory: OMatrix::<T, P, N>::zeros_generic(P::from_usize(p), N::from_usize(n)),
            feedforward: OVector::<T, N>::zeros_generic(N::from_usize(n), U1),
        };
        let mut u = vec![0.0_f64; n];
        let mut failures = 0;
        let limits = run
            .limit
            .map(|(l, _)| OVector::<T, N>::from_element_generic(N::from_usize(n), U1, T::lit(l.pos())));
        let dropout = run.dropout.map(|(from, len, zero)| {
            let from = usize::from(from) % steps;
            (from, from + usize::from(len), hold(zero))
        });
        for k in 0..steps {
            let t = k as f64 * dt;
            for i in 0..n {
                for d in 0..=p {
                    // d-th derivative of A sin(ωt + i).
                    let value = amplitude
                        * frequency.powi(d as i32)
                        * (frequency * t + i as f64 + d as f64 * core::f64::consts::FRAC_PI_2).sin();
                    if d < p {
                        reference.trajectory[(d, i)] = T::lit(value);
                    } else {
                        reference.feedforward[i] = T::lit(value);
                    }
                }
            }
            for (entry, &s) in x.iter_mut().zip(&state) {
                rng ^= rng << 13;
                rng ^= rng >> 7;
                rng ^= rng << 17;
                let uniform = (rng >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                *entry = T::lit(s + noise * uniform);
            }
            if let Some((at, index, value)) = run.spike
                && usize::from(at) % steps == k
            {
                let len = x.len();
                x[usize::from(index) % len] = T::lit(value.get());
            }
            let missing = dropout.filter(|&(from, to, _)| (from..to).contains(&k));
            if missing.is_some() {
                x[0] = T::lit(f64::NAN);
            }
            let options = StepOptions {
                input_limits: limits.as_ref(),
                saturation: run.limit.map_or(Saturation::default(), |(_, k)| saturation(k)),
                on_missing: missing.map(|(_, _, h)| h),
            };
            let with = limits.is_some() || missing.is_some();
            if self.step(c, &x, &reference, T::lit(dt), with.then_some(&options)) {
                failures = 0;
                for (ui, &v) in u.iter_mut().zip(c.control().iter()) {
                    *ui = v.to_f64();
                }
            } else {
                failures += 1;
                if failures >= 8 {
                    break;
                }
            }
            // The plant, one Euler step: chain of integrators per subsystem.
            let mut finite = true;
            for i in 0..n {
                let y = state[i * p];
                let top: f64 = drift * y.sin() + (0..n).map(|j| g[i * n + j] * u[j]).sum::<f64>();
                for d in 0..p {
                    let derivative = if d + 1 < p { state[i * p + d + 1] } else { top };
                    state[i * p + d] += dt * derivative;
                }
                finite &= state[i * p..(i + 1) * p].iter().all(|v| v.is_finite());
            }
            if !finite {
                break;
            }
        }
    }

    /// `missing_step`: never fails, counts a step and a missing measurement, adapts nothing, and holds the
    /// control at 0 or as it was.
    fn missing<T, N, P, K, L, M>(&mut self, c: &mut Controller<T, N, P, K, L, M>, zero: bool)
    where
        T: Real,
        N: DimMul<N>,
        P: Dim,
        K: Dim,
        L: Dim,
        M: Dim,
        DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
    {
        self.before.take(c);
        let before = c.counters();
        let last: Vec<u64> = c.control().iter().map(|&v| bits(v)).collect();
        let report = c.missing_step(hold(zero));
        count::step(true);
        assert!(
            !report.measured && !report.adapted,
            "missing_step: reported a measurement or an update"
        );
        assert!(report.u.iter().all(|v| v.is_finite()), "missing_step: a non-finite u");
        let held: Vec<u64> = report.u.iter().map(|&v| bits(v)).collect();
        if zero {
            assert!(
                report.u.iter().all(|&v| v == T::zero()),
                "missing_step: Hold::Zero gave u != 0"
            );
        } else {
            assert_eq!(held, last, "missing_step: Hold::Last changed u");
        }
        let after = c.counters();
        assert_eq!(after.steps, before.steps.saturating_add(1), "missing_step: steps");
        assert_eq!(after.missing, before.missing.saturating_add(1), "missing_step: missing");
        self.after.take(c);
        let len = c.parameters().theta_c.len() + c.parameters().theta_a.len() + c.parameters().omega.len();
        assert_eq!(
            self.before.bits[..len],
            self.after.bits[..len],
            "missing_step: the parameters moved"
        );
    }

    fn set_parameters<T, N, P, K, L, M>(
        &mut self,
        c: &mut Controller<T, N, P, K, L, M>,
        values: &[ParameterValue],
        wrong_rules: bool,
    ) where
        T: Real,
        N: DimMul<N>,
        P: Dim,
        K: Dim,
        L: Dim,
        M: Dim,
        DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
    {
        let d = c.design();
        let (n, b) = (d.subsystems(), d.settings().bounds);
        let m = d.rules() + usize::from(wrong_rules && M::try_to_usize().is_none());
        let limits = [
            b.centres + b.boundary_layer,
            b.spreads + b.boundary_layer,
            b.credits + b.boundary_layer,
        ];
        let value = |block: usize, k: usize| -> T {
            match values.get(k % values.len().max(1)) {
                None => T::zero(),
                Some(ParameterValue::Value(v)) => T::lit(v.get()),
                Some(ParameterValue::Edge(negative, ulps)) => {
                    let edge = ulp_step(limits[block], i32::from(*ulps));
                    if *negative { -edge } else { edge }
                }
            }
        };
        let theta_c: Vec<T> = (0..m * n).map(|k| value(0, k)).collect();
        let theta_a: Vec<T> = (0..m * n).map(|k| value(1, m * n + k)).collect();
        let omega: Vec<T> = (0..m * n * n).map(|k| value(2, 2 * m * n + k)).collect();
        let Ok(parameters) = Parameters::<T, N, M>::from_slices(n, m, &theta_c, &theta_a, &omega) else {
            return;
        };
        self.before.take(c);
        match c.set_parameters(parameters.clone()) {
            Ok(()) => {
                assert!(
                    same_bits(c.parameters(), &parameters),
                    "set_parameters: stored other values"
                );
                in_box(c);
                assert_eq!(
                    c.counters(),
                    self.before.counters,
                    "set_parameters changed the counters"
                );
            }
            Err(e) => self.unchanged(c, "set_parameters", e),
        }
    }

    fn restore<T, N, P, K, L, M>(&mut self, c: &mut Controller<T, N, P, K, L, M>)
    where
        T: Real,
        N: DimMul<N>,
        P: Dim,
        K: Dim,
        L: Dim,
        M: Dim,
        DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
    {
        let restored = Controller::new(c.design().clone(), c.parameters().clone());
        let mut restored = match restored {
            Ok(r) => r,
            Err(e) => panic!("restore: a reachable state was refused: {e}"),
        };
        restored.set_counters(c.counters());
        restored.freeze(c.frozen());
        assert!(
            same_bits(restored.parameters(), c.parameters()),
            "restore: other parameters"
        );
        // A step from a restored state and from the original, on the same input, must agree bit for bit.
        let (n, p) = (c.design().subsystems(), c.design().order());
        let x = OMatrix::<T, P, N>::from_fn_generic(P::from_usize(p), N::from_usize(n), |r, k| {
            T::lit(0.1 * (r + 2 * k) as f64 - 0.2)
        });
        let reference = Reference {
            trajectory: OMatrix::<T, P, N>::zeros_generic(P::from_usize(p), N::from_usize(n)),
            feedforward: OVector::<T, N>::zeros_generic(N::from_usize(n), U1),
        };
        let dt = T::lit(1e-3);
        let mut twin = c.clone();
        let a = self.step(&mut twin, &x, &reference, dt, None);
        let b = self.step(&mut restored, &x, &reference, dt, None);
        assert_eq!(a, b, "restore: one step succeeded, the other failed");
        assert!(
            same_bits(twin.parameters(), restored.parameters()),
            "restore: the parameters diverged"
        );
        assert_eq!(twin.counters(), restored.counters(), "restore: the counters diverged");
        if a {
            // After a successful step every buffer is recomputed: the whole observable state agrees.
            self.before.take(&twin);
            self.after.take(&restored);
            assert!(
                self.before == self.after,
                "restore: the restored controller stepped differently"
            );
        }
    }
}

/// `value` moved by `ulps` units in the last place (toward +∞ for positive `ulps`).
fn ulp_step<T: Real>(value: T, ulps: i32) -> T {
    let mut v = value;
    let (up, count) = (ulps > 0, ulps.unsigned_abs());
    for _ in 0..count {
        let eps = v.abs() * T::default_epsilon() * T::lit(0.5);
        let eps = if eps > T::zero() {
            eps
        } else {
            T::min_value().unwrap_or_else(T::zero).abs()
        };
        let next = if up { v + eps } else { v - eps };
        if next == v {
            break;
        }
        v = next;
    }
    v
}

fn same_bits<T, N, M>(a: &Parameters<T, N, M>, b: &Parameters<T, N, M>) -> bool
where
    T: Real,
    N: DimMul<N>,
    M: Dim,
    DefaultAllocator: nalgebra::allocator::Allocator<M, N> + nalgebra::allocator::Allocator<M, nalgebra::DimProd<N, N>>,
{
    let eq = |x: &[T], y: &[T]| x.len() == y.len() && x.iter().zip(y).all(|(&u, &v)| bits(u) == bits(v));
    eq(a.theta_c.as_slice(), b.theta_c.as_slice())
        && eq(a.theta_a.as_slice(), b.theta_a.as_slice())
        && eq(a.omega.as_slice(), b.omega.as_slice())
}

/// Asserts that every parameter is finite and, for the component-wise projection, inside M + ε*; and that the
/// symmetric variant keeps ω_ij = ω_ji bit for bit.
pub fn in_box<T, N, P, K, L, M>(c: &Controller<T, N, P, K, L, M>)
where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    let s = c.design().settings();
    let b = s.bounds;
    let theta = c.parameters();
    let blocks = [
        ("theta_c", theta.theta_c.as_slice(), b.centres + b.boundary_layer),
        ("theta_a", theta.theta_a.as_slice(), b.spreads + b.boundary_layer),
        ("omega", theta.omega.as_slice(), b.credits + b.boundary_layer),
    ];
    for (name, values, limit) in blocks {
        for &v in values {
            assert!(v.is_finite(), "{name}: non-finite parameter {v:?} after Ok");
            if s.projection == Projection::Componentwise {
                assert!(v.abs() <= limit, "{name}: {v:?} outside M + eps* = {limit:?} after Ok");
            }
        }
    }
    if s.symmetric {
        assert!(theta.credits_symmetric(), "symmetric variant: omega_ij != omega_ji");
    }
}

/// A `rows × cols` matrix of `values` (cycling), for runtime sizes of any shape; fixed sizes keep their own.
fn matrix<T: Real, R: Dim, C: Dim>(rows: usize, cols: usize, values: &[Num]) -> OMatrix<T, R, C>
where
    DefaultAllocator: nalgebra::allocator::Allocator<R, C>,
{
    let rows = R::try_to_usize().unwrap_or(rows);
    let cols = C::try_to_usize().unwrap_or(cols);
    OMatrix::from_fn_generic(R::from_usize(rows), C::from_usize(cols), |r, c| {
        T::lit(cycle(values, c * rows + r))
    })
}
