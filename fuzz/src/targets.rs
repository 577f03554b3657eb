//! The fuzz targets, one function each over the raw bytes (see `fuzz_targets/`).

use arbitrary::{Arbitrary, Result as ArbResult, Unstructured};
use nalgebra::{Const, DMatrix, DefaultAllocator, Dim, DimMin, DimMul, Dyn, OMatrix, OVector, U1, U2, U3};
use nfcore::dims::ControllerAllocator;
use nfcore::{Parameters, Real, riccati};

use crate::checks;
use crate::count;
use crate::num::{Num, cycle};
use crate::session::{self, Op, Run};
use crate::spec::{self, AlphaSpec, DesignSpec, InitialSpec, LabelSpec, RiccatiSpec, ShapeSpec, Sizes, SupervisorSpec};

/// Whether `NFCORE_FUZZ_PRINT` is set: each target then prints its decoded input (to read a reproducer).
fn print_inputs() -> bool {
    static PRINT: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *PRINT.get_or_init(|| std::env::var_os("NFCORE_FUZZ_PRINT").is_some())
}

/// Prints `value` when [`print_inputs`].
fn show(value: &impl core::fmt::Debug) {
    if print_inputs() {
        eprintln!("{value:#?}");
    }
}

/// Steps per input of the step targets: the calls, then a closed-loop run of 512 to 2047 steps.
const STEP_BUDGET: usize = 20_000;
/// Steps per input of the design target, whose designs may be large.
const DESIGN_STEP_BUDGET: usize = 256;
/// Parameter updates per input of the design target (steps × learned parameters).
const DESIGN_UPDATE_BUDGET: usize = 1 << 20;

/// The design every step target falls back to when the fuzzed one is refused, so that every input steps a
/// controller: three TYPE III labels per input, poles at −5, Q = 10 I, ρ = 10.
pub fn reference_design() -> DesignSpec {
    let lr = |c: f64| LabelSpec::Lr(Num::of(c), Num::of(0.5), Num::of(0.5), ShapeSpec::III(Num::of(2.0)));
    DesignSpec {
        labels: vec![lr(-0.5), lr(0.0), lr(0.5)],
        inputs: vec![0, 1, 2, 3],
        wild_inputs: false,
        shift: Num::of(0.0),
        shape: ShapeSpec::III(Num::of(2.0)),
        alpha: AlphaSpec::Poles(vec![Num::of(5.0)]),
        riccati: RiccatiSpec::Solve(Num::of(10.0), Num::of(10.0)),
        gains: vec![Num::of(20.0), Num::of(1.0)],
        symmetric_gains: true,
        bounds: [Num::of(20.0), Num::of(5.0), Num::of(2.0), Num::of(0.05)],
        deadzone: Num::of(0.01),
        supervisor: SupervisorSpec::Spd(Num::of(0.1)),
        radial: false,
        symmetric: false,
        adapt_spreads: false,
        initial: InitialSpec::Zeros,
    }
}

/// A session on the fuzzed design (or the reference design where it is refused).
fn session_on<T, N, P, K, L, M>(spec: &DesignSpec, sizes: &Sizes, ops: &[Op], run: &Run, budget: usize)
where
    T: Real,
    N: DimMul<N>,
    P: DimMin<P, Output = P>,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    let built = spec::build::<T, N, P, K, L, M>(spec, sizes).or_else(|| spec::build(&reference_design(), sizes));
    let Some((design, parameters)) = built else {
        panic!("the reference design was refused at {sizes:?}");
    };
    let mut c = spec::controller(design, parameters);
    session::run(&mut c, ops, run, budget);
}

/// `step_fixed`: `Const` sizes, f64 and f32: (n, p) = (2, 2) with 3 × 3 rules over two inputs, or (1, 3) with
/// 5 rules over one input; an arbitrary design and an arbitrary sequence of calls.
pub fn step_fixed(data: &[u8]) {
    let _ = fixed(Unstructured::new(data));
    count::execution_done();
}

fn fixed(mut u: Unstructured<'_>) -> ArbResult<()> {
    let (single, f32): (bool, bool) = u.arbitrary()?;
    let spec = DesignSpec::arbitrary(&mut u)?;
    let run = Run::arbitrary(&mut u)?;
    let ops = Vec::<Op>::arbitrary_take_rest(u)?;
    show(&(single, f32, &spec, &run, &ops));
    let two = Sizes {
        subsystems: 2,
        order: 2,
        labels: vec![3, 3],
    };
    let one = Sizes {
        subsystems: 1,
        order: 3,
        labels: vec![5],
    };
    match (single, f32) {
        (false, false) => session_on::<f64, U2, U2, U2, Const<6>, Const<9>>(&spec, &two, &ops, &run, STEP_BUDGET),
        (false, true) => session_on::<f32, U2, U2, U2, Const<6>, Const<9>>(&spec, &two, &ops, &run, STEP_BUDGET),
        (true, false) => session_on::<f64, U1, U3, U1, Const<5>, Const<5>>(&spec, &one, &ops, &run, STEP_BUDGET),
        (true, true) => session_on::<f32, U1, U3, U1, Const<5>, Const<5>>(&spec, &one, &ops, &run, STEP_BUDGET),
    }
    Ok(())
}

/// `step_dynamic`: `Dyn` sizes (n, p ≤ 3, up to 3 inputs of up to 4 labels), f64 and f32, wrong runtime shapes
/// included.
pub fn step_dynamic(data: &[u8]) {
    let _ = dynamic(Unstructured::new(data));
    count::execution_done();
}

fn dynamic(mut u: Unstructured<'_>) -> ArbResult<()> {
    let f32: bool = u.arbitrary()?;
    let sizes = Sizes::arbitrary_within(&mut u, 3, 3, 3, 4)?;
    let spec = DesignSpec::arbitrary(&mut u)?;
    let run = Run::arbitrary(&mut u)?;
    let ops = Vec::<Op>::arbitrary_take_rest(u)?;
    show(&(f32, &sizes, &spec, &run, &ops));
    if f32 {
        session_on::<f32, Dyn, Dyn, Dyn, Dyn, Dyn>(&spec, &sizes, &ops, &run, STEP_BUDGET);
    } else {
        session_on::<f64, Dyn, Dyn, Dyn, Dyn, Dyn>(&spec, &sizes, &ops, &run, STEP_BUDGET);
    }
    Ok(())
}

/// `design`: building a design from arbitrary sizes (up to 48 inputs, so rule counts that overflow or exceed
/// memory), α, Q, ρ or a given P, labels, gains, bounds and supervisor; an accepted design must have a Hurwitz
/// α, and its controller is then stepped.
pub fn design(data: &[u8]) {
    let _ = design_case(Unstructured::new(data));
    count::execution_done();
}

fn design_case(mut u: Unstructured<'_>) -> ArbResult<()> {
    let f32: bool = u.arbitrary()?;
    let sizes = if u.ratio(1, 8)? {
        Sizes::arbitrary_within(&mut u, 8, 8, 48, 3)?
    } else {
        Sizes::arbitrary_within(&mut u, 4, 6, 4, 4)?
    };
    let spec = DesignSpec::arbitrary(&mut u)?;
    let run = Run::arbitrary(&mut u)?;
    let ops = Vec::<Op>::arbitrary_take_rest(u)?;
    show(&(f32, &sizes, &spec, &run, &ops));
    if f32 {
        accepted_design::<f32>(&spec, &sizes, &ops, &run);
    } else {
        accepted_design::<f64>(&spec, &sizes, &ops, &run);
    }
    Ok(())
}

fn accepted_design<T: Real>(spec: &DesignSpec, sizes: &Sizes, ops: &[Op], run: &Run) {
    let Some((design, parameters)) = spec::build::<T, Dyn, Dyn, Dyn, Dyn, Dyn>(spec, sizes) else {
        return;
    };
    assert_eq!(design.subsystems(), sizes.subsystems);
    assert_eq!(design.order(), sizes.order);
    assert_eq!(Some(design.rules()), sizes.rules(), "the rule count");
    for column in design.alpha().column_iter() {
        let alpha: Vec<f64> = column.iter().map(|v| v.to_f64()).collect();
        assert!(
            !checks::certainly_unstable(&alpha),
            "a design was accepted with alpha = {alpha:?}, which is not Hurwitz"
        );
    }
    // A step costs about one update per learned parameter: large designs get fewer steps, so that no input
    // runs for seconds (the ceilings allow 2²⁴ parameters).
    let (n, m) = (design.subsystems(), design.rules());
    let budget = (DESIGN_UPDATE_BUDGET / (m * (2 * n + n * n)).max(1)).clamp(1, DESIGN_STEP_BUDGET);
    let mut c = spec::controller(design, parameters);
    session::run(&mut c, ops, run, budget);
}

/// The input of the `riccati` target.
#[derive(Arbitrary, Debug)]
pub struct RiccatiInput {
    /// Solve in f32.
    pub f32: bool,
    /// Use the fixed order 3 (`Const`) rather than `order`.
    pub fixed: bool,
    /// The order p (mod 9: 0 to 8).
    pub order: u8,
    /// α, giving the companion matrix A.
    pub alpha: AlphaSpec,
    /// A raw A instead of the companion matrix (row-major, cycling).
    pub a: Option<Vec<Num>>,
    /// Q: `q I` (one value) or raw (row-major, cycling).
    pub q: Vec<Num>,
    /// ρ.
    pub rho: Num,
}

/// `riccati`: `companion`, `gamma_star` and `solve` on arbitrary α (or a raw A), Q and ρ, f64 and f32, fixed
/// and runtime orders. An `Ok` P is finite, exactly symmetric, positive definite, solves (35) to the reported
/// residual, and its closed loop `A + ρ⁻² b bᵀ P` is Hurwitz; an `Ok` γ* is finite and below ρ.
pub fn riccati(data: &[u8]) {
    if let Ok(input) = RiccatiInput::arbitrary_take_rest(Unstructured::new(data)) {
        show(&input);
        match (input.fixed, input.f32) {
            (true, false) => riccati_case::<f64, U3>(&input, U3),
            (true, true) => riccati_case::<f32, U3>(&input, U3),
            (false, false) => riccati_case::<f64, Dyn>(&input, Dyn(usize::from(input.order % 9))),
            (false, true) => riccati_case::<f32, Dyn>(&input, Dyn(usize::from(input.order % 9))),
        }
    }
    count::execution_done();
}

fn riccati_case<T, P>(input: &RiccatiInput, order: P)
where
    T: Real,
    P: DimMin<P, Output = P>,
    DefaultAllocator: nalgebra::allocator::Allocator<P, P> + nalgebra::allocator::Allocator<P>,
{
    let p = order.value();
    let alpha_values = input.alpha.values(p, 1);
    let alpha = OVector::<T, P>::from_fn_generic(order, U1, |k, _| T::lit(alpha_values[k]));
    let a = match &input.a {
        Some(raw) => OMatrix::<T, P, P>::from_fn_generic(order, order, |r, c| T::lit(cycle(raw, r * p + c))),
        None => match riccati::companion(&alpha) {
            Ok(a) => {
                assert!(a.iter().all(|v| v.is_finite()), "companion: Ok but not finite");
                a
            }
            Err(_) => return,
        },
    };
    let q = if input.q.len() == 1 {
        OMatrix::<T, P, P>::identity_generic(order, order) * T::lit(input.q[0].get())
    } else {
        OMatrix::<T, P, P>::from_fn_generic(order, order, |r, c| T::lit(cycle(&input.q, r * p + c)))
    };
    let b = riccati::input_vector::<T, P>(order);
    let rho = T::lit(input.rho.get());
    let to_f64 = |m: &OMatrix<T, P, P>| DMatrix::from_fn(p, p, |r, c| m[(r, c)].to_f64());
    let eps = T::default_epsilon().to_f64();
    let unstable = match &input.a {
        Some(_) => checks::certainly_not_hurwitz(&to_f64(&a)),
        None => checks::certainly_unstable(&alpha.iter().map(|v| v.to_f64()).collect::<Vec<_>>()),
    };
    if let Ok(gamma) = riccati::gamma_star(&a, &b, &q) {
        assert!(gamma.is_finite() && gamma >= T::zero(), "gamma_star: Ok({gamma:?})");
        assert!(!unstable, "gamma_star: Ok for an A that is not Hurwitz");
    }
    let Ok(solution) = riccati::solve(&a, &b, &q, rho) else {
        return;
    };
    let sol = &solution.p;
    assert!(sol.iter().all(|v| v.is_finite()), "solve: Ok with a non-finite P");
    assert!(sol == &sol.transpose(), "solve: P not exactly symmetric");
    assert!(
        nalgebra::Cholesky::new(sol.clone()).is_some(),
        "solve: P not positive definite"
    );
    assert!(solution.gamma_star < rho, "solve: Ok with rho <= gamma*");
    assert!(
        solution.residual.is_finite() && solution.residual.to_f64() <= eps.sqrt(),
        "solve: Ok with a reported residual {:?}",
        solution.residual
    );
    let (a64, q64, p64) = (to_f64(&a), to_f64(&q), to_f64(sol));
    let (residual, scale) = checks::riccati_residual(&a64, &q64, &p64, rho.to_f64());
    assert!(
        residual <= eps.sqrt() + 64.0 * eps * scale,
        "solve: the residual of (35) recomputed in f64 is {residual} (scale {scale})"
    );
    let gain = 1.0 / (rho.to_f64() * rho.to_f64());
    let mut closed = a64.clone();
    for c in 0..p {
        closed[(p - 1, c)] += gain * p64[(p - 1, c)];
    }
    if let Some((abscissa, _)) = checks::spectral_abscissa(&closed) {
        assert!(
            abscissa <= eps.sqrt() * closed.norm(),
            "solve: the closed loop A + rho^-2 b b'P has an eigenvalue at re = {abscissa}"
        );
    }
}

/// A size: mostly small, sometimes any `usize` (products that overflow, allocations that cannot succeed).
#[derive(Arbitrary, Clone, Copy, Debug)]
pub enum Size {
    /// 0 to 255.
    Small(u8),
    /// Anything.
    Huge(u64),
}

impl Size {
    fn get(self) -> usize {
        match self {
            Size::Small(v) => usize::from(v),
            Size::Huge(v) => usize::try_from(v).unwrap_or(usize::MAX),
        }
    }
}

/// The input of the `restore` target.
#[derive(Arbitrary, Debug)]
pub struct RestoreInput {
    /// f32 rather than f64.
    pub f32: bool,
    /// `from_slices` sizes (subsystems, rules) and slice lengths (each capped at 4096).
    pub slices: (Size, Size, u16, u16, u16),
    /// The values of the slices (cycling).
    pub values: Vec<Num>,
    /// The design of the session.
    pub design: DesignSpec,
    /// The closed-loop run after the calls.
    pub run: Run,
    /// The calls; a checkpoint round trip follows the last.
    pub ops: Vec<Op>,
}

/// `restore`: `Parameters::from_slices` with arbitrary sizes (overflowing products included) and values, then a
/// session of parameter and counter writes, restores and steps on fixed and runtime sizes, ending with a
/// checkpoint round trip.
pub fn restore(data: &[u8]) {
    if let Ok(input) = RestoreInput::arbitrary_take_rest(Unstructured::new(data)) {
        show(&input);
        if input.f32 {
            restore_case::<f32>(&input);
        } else {
            restore_case::<f64>(&input);
        }
    }
    count::execution_done();
}

fn restore_case<T: Real>(input: &RestoreInput) {
    let (n, m, lc, la, lw) = input.slices;
    let (n, m) = (n.get(), m.get());
    let slice = |len: u16, offset: usize| -> Vec<T> {
        (0..usize::from(len % 4097))
            .map(|k| T::lit(cycle(&input.values, offset + k)))
            .collect()
    };
    let (tc, ta, w) = (slice(lc, 0), slice(la, 1), slice(lw, 2));
    if let Ok(p) = Parameters::<T, Dyn, Dyn>::from_slices(n, m, &tc, &ta, &w) {
        assert_eq!((p.subsystems(), p.rules()), (n, m), "from_slices: other sizes");
        assert_eq!(p.theta_c.as_slice(), tc.as_slice());
        assert_eq!(p.theta_a.as_slice(), ta.as_slice());
        assert_eq!(p.omega.as_slice(), w.as_slice());
        assert!(
            tc.len() == n * m && w.len() == n * n * m,
            "from_slices: Ok with lengths that do not match"
        );
    }
    if let Ok(p) = Parameters::<T, U2, Const<9>>::from_slices(n, m, &tc, &ta, &w) {
        assert_eq!((n, m), (2, 9), "from_slices: Ok for fixed sizes other than the type's");
        assert_eq!(p.omega.as_slice(), w.as_slice());
    }
    let mut ops = input.ops.clone();
    ops.push(Op::Restore);
    let sizes = Sizes {
        subsystems: 2,
        order: 2,
        labels: vec![3, 3],
    };
    session_on::<T, U2, U2, U2, Const<6>, Const<9>>(&input.design, &sizes, &ops, &input.run, 4096);
    session_on::<T, Dyn, Dyn, Dyn, Dyn, Dyn>(&input.design, &sizes, &ops, &input.run, 4096);
}
