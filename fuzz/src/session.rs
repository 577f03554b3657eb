//! A fuzzed session on one controller: steps with arbitrary measurements, references and dt, closed-loop runs
//! against a small plant (many steps per input), freeze toggles, parameter and counter writes and restores,
//! interleaved; the invariants are checked after every call.

use arbitrary::Arbitrary;
use nalgebra::{DefaultAllocator, Dim, DimMul, OMatrix, OVector, U1};
use nfcore::dims::ControllerAllocator;
use nfcore::{Controller, Counters, Parameters, Projection, Real, Reference};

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
    },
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
                self.step(c, &x, &reference, T::lit(dt.get()));
            }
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
        let result = c.step(x, reference, dt);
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
                assert!(
                    !(adapted && (frozen || in_deadzone)),
                    "step: adapted while frozen or in the deadzone"
                );
                let projected = report.projected as u64;
                in_box(c);
                let after = c.counters();
                if before.steps < u64::MAX {
                    assert_eq!(after.steps, before.steps + 1, "step: the step counter");
                }
                if before.adaptations < u64::MAX && before.deadzone < u64::MAX {
                    assert_eq!(after.adaptations, before.adaptations + u64::from(adapted));
                    assert_eq!(after.deadzone, before.deadzone + u64::from(in_deadzone));
                }
                if before.supervisor_interventions < u64::MAX {
                    assert_eq!(
                        after.supervisor_interventions,
                        before.supervisor_interventions + u64::from(intervened)
                    );
                }
                if before.projections <= u64::MAX - projected {
                    assert_eq!(after.projections, before.projections + projected);
                }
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
            if self.step(c, &x, &reference, T::lit(dt)) {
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
        let a = self.step(&mut twin, &x, &reference, dt);
        let b = self.step(&mut restored, &x, &reference, dt);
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
