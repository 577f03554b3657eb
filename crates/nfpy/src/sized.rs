//! The nfcore controller behind a Python `Controller`: of fixed (`Const`) sizes for the shapes listed in
//! [`fixed_shapes!`], of runtime (`Dyn`) sizes for every other shape, behind one object-safe trait ([`Core`]).
//!
//! Both kinds run the same generic code on the same values in the same order, so they step bit for bit alike; the
//! fixed sizes let the compiler unroll the loops over subsystems, orders and rules and keep every buffer inline
//! (the pendulum's native step: 563 ns with `Dyn` sizes, 332 ns with `Const`, BENCHMARKS.md). Python sees no
//! difference but the speed.

use nalgebra::{Const, DMatrix, DVector, DefaultAllocator, Dim, DimMul, Dyn, OMatrix, OVector, U1};
use nfcore::dims::{ControllerAllocator, dim};
use nfcore::{Controller, Counters, Design, Error, Gains, GridRuleBase, Hold, Parameters, Reference, Saturation};
use nfcore::{Membership, StepOptions};

/// The controller with every size chosen at run time.
pub(crate) type DynController = Controller<f64, Dyn, Dyn, Dyn, Dyn, Dyn>;
/// Its design, as Python's `Design` holds it.
pub(crate) type DynDesign = Design<f64, Dyn, Dyn, Dyn, Dyn, Dyn>;
/// Its parameters, as Python's `Parameters` holds them.
pub(crate) type DynParameters = Parameters<f64, Dyn, Dyn>;
/// The reference of one call, in the binding's runtime-sized buffers.
pub(crate) type DynReference = Reference<f64, Dyn, Dyn>;

/// The shapes that run at fixed sizes, each `(n, p, K, L, M)`: `n` subsystems of order `p`, rule bases of `K`
/// inputs with `L` labels in all and `M` rules (every subsystem's rule base of the same `K` and `L`).
///
/// - the paper's pendulum `(1, 2, 2, 10, 25)` and robot `(2, 2, 4, 16, 256)`;
/// - for `n ∈ {1, 2}` and `p ∈ {1, 2, 3}`: grids of two inputs with 3, 5 or 7 labels each (9, 25 or 49 rules),
///   and for `n·p ≥ 4` the robot's four inputs with 4 labels each (256 rules); for `n = p = 1` (one state
///   variable) one input with 3, 5 or 7 labels. A rule base reads at most `n·p` different state variables.
///
/// Every other shape runs at runtime sizes. Each entry compiles one more copy of the controller (with its
/// multiversioned kernels), about 1.2 s of the binding's build each (BENCHMARKS.md, "Fixed sizes from Python and
/// a cheaper call"): the list holds the common shapes only.
macro_rules! fixed_shapes {
    ($with:ident) => {
        $with! {
            (1, 1, 1, 3, 3), (1, 1, 1, 5, 5), (1, 1, 1, 7, 7),
            (1, 2, 2, 6, 9), (1, 2, 2, 10, 25), (1, 2, 2, 14, 49),
            (1, 3, 2, 6, 9), (1, 3, 2, 10, 25), (1, 3, 2, 14, 49),
            (2, 1, 2, 6, 9), (2, 1, 2, 10, 25), (2, 1, 2, 14, 49),
            (2, 2, 2, 6, 9), (2, 2, 2, 10, 25), (2, 2, 2, 14, 49), (2, 2, 4, 16, 256),
            (2, 3, 2, 6, 9), (2, 3, 2, 10, 25), (2, 3, 2, 14, 49), (2, 3, 4, 16, 256),
        }
    };
}

/// `(n, p, K, L, M)` of a design.
pub(crate) type Shape = (usize, usize, usize, usize, usize);

macro_rules! shape_table {
    ($(($n:literal, $p:literal, $k:literal, $l:literal, $m:literal)),* $(,)?) => {
        /// The shapes of [`fixed_shapes!`].
        pub(crate) const FIXED_SHAPES: &[Shape] = &[$(($n, $p, $k, $l, $m)),*];

        /// The controller of `design` and `parameters` at the fixed sizes of `shape`, if `shape` is listed.
        fn fixed(shape: Shape, design: &DynDesign, parameters: &DynParameters) -> Option<nfcore::Result<Box<dyn Core>>> {
            match shape {
                $(($n, $p, $k, $l, $m) => Some(
                    Sized::<Const<$n>, Const<$p>, Const<$k>, Const<$l>, Const<$m>>::of(design, parameters)
                        .map(|core| Box::new(core) as Box<dyn Core>),
                ),)*
                _ => None,
            }
        }
    };
}

fixed_shapes!(shape_table);

/// The shape `(n, p, K, L, M)` of `design`, `K` and `L` those of the first rule base.
pub(crate) fn shape_of(design: &DynDesign) -> Shape {
    let (k, l) = design.rule_base(0).map_or((0, 0), |rb| {
        let labels = (0..rb.inputs()).filter_map(|k| rb.labels(k)).map(<[_]>::len).sum();
        (rb.inputs(), labels)
    });
    (design.subsystems(), design.order(), k, l, design.rules())
}

/// The controller of `design` starting from `parameters`: at fixed sizes when its shape is listed in
/// [`fixed_shapes!`] (and its rule bases agree in `K` and `L`), at runtime sizes otherwise.
///
/// # Errors
/// The runtime-sized controller's: the fixed-size one is built only from a valid one.
pub(crate) fn core(design: &DynDesign, parameters: DynParameters) -> nfcore::Result<Box<dyn Core>> {
    let runtime = Sized::from_controller(DynController::new(design.clone(), parameters)?);
    Ok(promote(design, runtime))
}

/// The runtime-sized controller of `design` itself (for the tests: the same design, never at fixed sizes).
pub(crate) fn dyn_core(design: &DynDesign, parameters: DynParameters) -> nfcore::Result<Box<dyn Core>> {
    Ok(Box::new(Sized::from_controller(DynController::new(
        design.clone(),
        parameters,
    )?)))
}

/// `runtime` at fixed sizes if its shape is listed; unchanged if not, or if the conversion fails (it cannot for
/// a valid design of a listed shape, but a failure must not lose a valid controller).
fn promote(design: &DynDesign, runtime: Sized<Dyn, Dyn, Dyn, Dyn, Dyn>) -> Box<dyn Core> {
    match fixed(shape_of(design), design, runtime.core.parameters()) {
        Some(Ok(mut fixed)) => {
            fixed.freeze(runtime.core.frozen());
            fixed.set_counters(runtime.core.counters());
            fixed
        }
        _ => Box::new(runtime),
    }
}

/// What one step reports besides `u` and σ (owned, so it leaves the GIL-free part).
#[derive(Clone, Copy)]
pub(crate) struct Summary {
    pub in_deadzone: bool,
    pub adapted: bool,
    pub projected: usize,
    pub supervisor_raised: usize,
    pub coupling_scale: f64,
    pub supervised: bool,
    pub lyapunov: f64,
    pub saturated: usize,
    pub measured: bool,
}

/// The cascade view's values, every matrix `n × n` in C (row-major) order.
pub(crate) struct CascadeValues {
    pub d: Vec<f64>,
    pub c: Vec<f64>,
    pub u0: Vec<f64>,
    pub w: Option<Vec<f64>>,
    pub cascade_u: Option<Vec<f64>>,
    pub u: Vec<f64>,
}

/// What the binding does with an nfcore controller of any sizes; the inputs come in the binding's runtime-sized
/// buffers, whose shapes it has checked against the design.
pub(crate) trait Core: Send {
    /// Whether the sizes are fixed.
    fn fixed(&self) -> bool;
    /// A copy.
    fn boxed_clone(&self) -> Box<dyn Core>;
    /// One step, as nfcore's `step_with`.
    fn step(
        &mut self,
        x: &DMatrix<f64>,
        reference: &DynReference,
        dt: f64,
        limits: Option<&DVector<f64>>,
        saturation: Saturation,
        on_missing: Option<Hold>,
    ) -> nfcore::Result<Summary>;
    /// The control without adapting, as nfcore's `evaluate`.
    fn evaluate(&mut self, x: &DMatrix<f64>, reference: &DynReference) -> nfcore::Result<()>;
    /// nfcore's `cascade`.
    fn cascade(&mut self, x: &DMatrix<f64>, reference: &DynReference) -> nfcore::Result<CascadeValues>;
    /// The last control.
    fn control(&self) -> &[f64];
    /// The last σ.
    fn sigma(&self) -> &[f64];
    /// The last V.
    fn lyapunov(&self) -> f64;
    /// nfcore's `restore_observables`.
    fn restore_observables(&mut self, u: &[f64], sigma: &[f64], lyapunov: f64) -> nfcore::Result<()>;
    /// A copy of the parameters at runtime sizes.
    fn parameters(&self) -> DynParameters;
    /// nfcore's `set_parameters`, with its errors.
    fn set_parameters(&mut self, parameters: DynParameters) -> nfcore::Result<()>;
    /// The parameter norms of subsystem `i`.
    fn norms(&self, i: usize) -> Option<(f64, f64, f64)>;
    /// nfcore's `freeze`.
    fn freeze(&mut self, frozen: bool);
    /// nfcore's `frozen`.
    fn frozen(&self) -> bool;
    /// nfcore's `counters`.
    fn counters(&self) -> Counters;
    /// nfcore's `set_counters`.
    fn set_counters(&mut self, counters: Counters);
    /// nfcore's `reset_counters`.
    fn reset_counters(&mut self);
    /// nfcore's `strengths`.
    fn strengths(&self, i: usize) -> Option<&[f64]>;
    /// nfcore's `implication_locations`.
    fn implication_locations(&self, i: usize, out: &mut [f64]) -> nfcore::Result<()>;
}

/// A controller of sizes `N, P, K, L, M` with input buffers of its sizes.
struct Sized<N, P, K, L, M>
where
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    core: Controller<f64, N, P, K, L, M>,
    x: OMatrix<f64, P, N>,
    reference: Reference<f64, P, N>,
    limits: OVector<f64, N>,
}

impl<N, P, K, L, M> Clone for Sized<N, P, K, L, M>
where
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    fn clone(&self) -> Self {
        Self {
            core: self.core.clone(),
            x: self.x.clone(),
            reference: self.reference.clone(),
            limits: self.limits.clone(),
        }
    }
}

impl<N, P, K, L, M> Sized<N, P, K, L, M>
where
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    fn from_controller(core: Controller<f64, N, P, K, L, M>) -> Self {
        let n = N::from_usize(core.design().subsystems());
        let p = P::from_usize(core.design().order());
        Self {
            core,
            x: OMatrix::zeros_generic(p, n),
            reference: Reference {
                trajectory: OMatrix::zeros_generic(p, n),
                feedforward: OVector::zeros_generic(n, U1),
            },
            limits: OVector::zeros_generic(n, U1),
        }
    }

    /// The controller of `design` and `parameters` at these sizes, value for value (checked: an error, never a
    /// panic, when a size differs).
    fn of(design: &DynDesign, parameters: &DynParameters) -> nfcore::Result<Self> {
        let (n, p, m) = (design.subsystems(), design.order(), design.rules());
        let nd: N = dim("subsystems", n)?;
        let pd: P = dim("order", p)?;
        let mut bases = Vec::with_capacity(n);
        let mut riccati = Vec::with_capacity(n);
        for i in 0..n {
            let rb = design
                .rule_base(i)
                .ok_or(Error::Inconsistent("a subsystem without a rule base"))?;
            let inputs: Vec<usize> = (0..rb.inputs()).filter_map(|k| rb.input_index(k)).collect();
            let labels: Vec<&[Membership<f64>]> = (0..rb.inputs()).filter_map(|k| rb.labels(k)).collect();
            bases.push(GridRuleBase::<f64, K, L, M>::new(&inputs, &labels)?);
            let pm = design
                .riccati(i)
                .ok_or(Error::Inconsistent("a subsystem without its P"))?;
            riccati.push(matrix(pd, pd, pm.as_slice())?);
        }
        let g = design.gains();
        let fixed = Design::new(
            OVector::from_iterator_generic(nd, U1, bases),
            design.shape(),
            matrix(pd, nd, design.alpha().as_slice())?,
            OVector::from_iterator_generic(nd, U1, riccati),
            Gains {
                centres: matrix(nd, U1, g.centres.as_slice())?,
                spreads: matrix(nd, U1, g.spreads.as_slice())?,
                credits: matrix(nd, nd, g.credits.as_slice())?,
            },
            design.settings(),
        )?;
        let theta = Parameters::from_slices(
            n,
            m,
            parameters.theta_c.as_slice(),
            parameters.theta_a.as_slice(),
            parameters.omega.as_slice(),
        )?;
        Ok(Self::from_controller(Controller::new(fixed, theta)?))
    }

    /// Copies the inputs into the buffers of these sizes (of as many entries: the binding checked the shapes).
    fn load(&mut self, x: &DMatrix<f64>, reference: &DynReference) {
        copy(x.as_slice(), self.x.as_mut_slice());
        copy(
            reference.trajectory.as_slice(),
            self.reference.trajectory.as_mut_slice(),
        );
        copy(
            reference.feedforward.as_slice(),
            self.reference.feedforward.as_mut_slice(),
        );
    }
}

/// A matrix of `rows × cols` from column-major `values`, checked (not a panic) when the length differs.
fn matrix<R: Dim, C: Dim>(rows: R, cols: C, values: &[f64]) -> nfcore::Result<OMatrix<f64, R, C>>
where
    DefaultAllocator: nalgebra::allocator::Allocator<R, C>,
{
    if values.len() != rows.value() * cols.value() {
        return Err(Error::Dimension {
            name: "a design matrix at fixed sizes",
            expected: rows.value() * cols.value(),
            found: values.len(),
        });
    }
    Ok(OMatrix::from_column_slice_generic(rows, cols, values))
}

/// Copies `from` into `to` entry by entry.
fn copy(from: &[f64], to: &mut [f64]) {
    to.iter_mut().zip(from).for_each(|(t, &f)| *t = f);
}

/// `m` in C (row-major) order.
fn rows<N: Dim>(m: &OMatrix<f64, N, N>) -> Vec<f64>
where
    DefaultAllocator: nalgebra::allocator::Allocator<N, N>,
{
    m.transpose().as_slice().to_vec()
}

impl<N, P, K, L, M> Core for Sized<N, P, K, L, M>
where
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
    Controller<f64, N, P, K, L, M>: Send,
    OMatrix<f64, P, N>: Send,
    OVector<f64, N>: Send,
    Self: 'static,
{
    fn fixed(&self) -> bool {
        N::try_to_usize().is_some()
    }

    fn boxed_clone(&self) -> Box<dyn Core> {
        Box::new(self.clone())
    }

    fn step(
        &mut self,
        x: &DMatrix<f64>,
        reference: &DynReference,
        dt: f64,
        limits: Option<&DVector<f64>>,
        saturation: Saturation,
        on_missing: Option<Hold>,
    ) -> nfcore::Result<Summary> {
        self.load(x, reference);
        if let Some(limits) = limits {
            copy(limits.as_slice(), self.limits.as_mut_slice());
        }
        let options = StepOptions {
            input_limits: limits.map(|_| &self.limits),
            saturation,
            on_missing,
        };
        let report = self.core.step_with(&self.x, &self.reference, dt, &options)?;
        Ok(Summary {
            in_deadzone: report.in_deadzone,
            adapted: report.adapted,
            projected: report.projected,
            supervisor_raised: report.supervisor.raised,
            coupling_scale: report.supervisor.coupling_scale,
            supervised: report.supervisor.intervened(),
            lyapunov: report.lyapunov,
            saturated: report.saturated,
            measured: report.measured,
        })
    }

    fn evaluate(&mut self, x: &DMatrix<f64>, reference: &DynReference) -> nfcore::Result<()> {
        self.load(x, reference);
        self.core.evaluate(&self.x, &self.reference).map(|_| ())
    }

    fn cascade(&mut self, x: &DMatrix<f64>, reference: &DynReference) -> nfcore::Result<CascadeValues> {
        self.load(x, reference);
        let cascade = self.core.cascade(&self.x, &self.reference)?;
        Ok(CascadeValues {
            d: rows(&cascade.d),
            c: rows(&cascade.c),
            u0: cascade.u0.as_slice().to_vec(),
            w: cascade.w.as_ref().map(rows),
            cascade_u: cascade.cascade_u.as_ref().map(|v| v.as_slice().to_vec()),
            u: cascade.u.as_slice().to_vec(),
        })
    }

    fn control(&self) -> &[f64] {
        self.core.control().as_slice()
    }

    fn sigma(&self) -> &[f64] {
        self.core.sigma().as_slice()
    }

    fn lyapunov(&self) -> f64 {
        self.core.lyapunov()
    }

    fn restore_observables(&mut self, u: &[f64], sigma: &[f64], lyapunov: f64) -> nfcore::Result<()> {
        self.core.restore_observables(u, sigma, lyapunov)
    }

    fn parameters(&self) -> DynParameters {
        let theta = self.core.parameters();
        let (n, m) = (theta.subsystems(), theta.rules());
        DynParameters {
            theta_c: DMatrix::from_column_slice(m, n, theta.theta_c.as_slice()),
            theta_a: DMatrix::from_column_slice(m, n, theta.theta_a.as_slice()),
            omega: DMatrix::from_column_slice(m, n * n, theta.omega.as_slice()),
        }
    }

    fn set_parameters(&mut self, parameters: DynParameters) -> nfcore::Result<()> {
        let d = self.core.design();
        // nfcore's first checks, with its messages, before the conversion to these sizes.
        for (name, expected, found) in [
            ("parameters (subsystems)", d.subsystems(), parameters.subsystems()),
            ("parameters (rules)", d.rules(), parameters.rules()),
        ] {
            if expected != found {
                return Err(Error::Dimension { name, expected, found });
            }
        }
        let theta = Parameters::from_slices(
            parameters.subsystems(),
            parameters.rules(),
            parameters.theta_c.as_slice(),
            parameters.theta_a.as_slice(),
            parameters.omega.as_slice(),
        )?;
        self.core.set_parameters(theta)
    }

    fn norms(&self, i: usize) -> Option<(f64, f64, f64)> {
        self.core.parameters().norms(i)
    }

    fn freeze(&mut self, frozen: bool) {
        self.core.freeze(frozen);
    }

    fn frozen(&self) -> bool {
        self.core.frozen()
    }

    fn counters(&self) -> Counters {
        self.core.counters()
    }

    fn set_counters(&mut self, counters: Counters) {
        self.core.set_counters(counters);
    }

    fn reset_counters(&mut self) {
        self.core.reset_counters();
    }

    fn strengths(&self, i: usize) -> Option<&[f64]> {
        self.core.strengths(i)
    }

    fn implication_locations(&self, i: usize, out: &mut [f64]) -> nfcore::Result<()> {
        self.core.implication_locations(i, out)
    }
}
