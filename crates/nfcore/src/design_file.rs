//! Design files: a design, and optionally a controller's learned state, as human-readable TOML that Python, Rust
//! and a heap-free firmware all load.
//!
//! ```toml
//! format = "neurofuzzy-design"
//! version = 1
//! subsystems = 1
//! order = 2
//! shape = { kind = "type_iii", b = 2.0 }   # type_i, type_ii, type_iii with b; type_iv with a3, a2, a1
//! alpha = [[10.0, 100.0]]                  # row i is α_i of (24), α_i[0] on the position error
//! riccati = [[[29.9, 0.1], [0.1, 0.3]]]    # P_i of (35), (n, p, p)
//! deadzone = 0.005                         # d_0 of (36)
//! projection = "componentwise"             # or "radial"
//! symmetric = false                        # the variant (39)
//! adapt_spreads = true
//!
//! [gains]                                  # (R_i)⁻¹ of (34)
//! centres = [50.0]
//! spreads = [100.0]
//! credits = [[1.0]]                        # entry (i, j) is (R_i^(j))⁻¹
//!
//! [bounds]                                 # M and ε* of (36)-(37)
//! centres = 15.0
//! spreads = 6.0
//! credits = 2.0
//! boundary_layer = 0.05
//!
//! [supervisor]
//! kind = "spd"                             # delta; or kind = "general" with delta_diagonal, delta_singular
//! delta = 0.1
//!
//! [[rule_base]]                            # once (shared by all subsystems) or once per subsystem
//! inputs = [0, 1]                          # state indices, x = (y_1, ẏ_1, …, y_2, …)
//! labels = [[{ kind = "lr", centre = -0.5, left = 0.26, right = 0.26, shape = { kind = "type_iii", b = 2.0 } }],
//!           [{ kind = "gaussian", centre = 0.0, width = 1.0 }]]
//! # label kinds: lr (centre, left, right, shape), gaussian (centre, width),
//! #              sigmoid_falling (centre, slope), sigmoid_rising (centre, slope)
//!
//! # A controller file adds the learned state:
//! [parameters]
//! theta_c = [[…m…]]                        # row i is θc_i
//! theta_a = [[…m…]]                        # row i is θa_i
//! omega = [[[…m…]]]                        # omega[i][j] is ω_ij
//!
//! [state]
//! frozen = false
//! counters = { steps = 0, adaptations = 0, deadzone = 0, supervisor_interventions = 0, projections = 0 }
//! ```
//!
//! Floats are written in their shortest round-trip form, so a file read and written again is the same file and a
//! design read from it is the same design, bit for bit. Unknown keys, missing keys, a wrong `format` or `version`,
//! and values the design rejects are `FileError`s that name the key.
//!
//! - With the `design-file` feature (std): `DesignFile` reads and writes the files and builds a [`Design`],
//!   [`Parameters`] and a [`Controller`] with `Dyn` sizes, or with `Const` sizes that match the file's.
//! - Always (no_std, no heap): [`ControllerData`] holds a controller file as fixed-size arrays, sizes as const
//!   generics, that a firmware's build script writes as Rust source with `DesignFile::to_rust` and the
//!   firmware builds its controller from with [`ControllerData::controller`].

use nalgebra::{Const, DefaultAllocator, Dim, DimMul, OMatrix, OVector, U1};

use crate::adaptation::Bounds;
use crate::controller::{Controller, Counters};
use crate::design::{Design, Gains, Settings};
use crate::dims::{ControllerAllocator, dim};
use crate::error::{Error, Result, all_finite};
use crate::membership::{Membership, Shape};
use crate::parameters::Parameters;
use crate::real::Real;
use crate::rule_base::GridRuleBase;
use crate::supervisor::Supervisor;

/// The value of the `format` key.
pub const FORMAT: &str = "neurofuzzy-design";
/// The version of the format this crate reads and writes.
pub const VERSION: u32 = 1;

/// An antecedent label as a file holds it: plain numbers, validated when the design is built.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Label {
    /// An LR set (12) with its own shape.
    Lr {
        /// Centre `c`.
        centre: f64,
        /// Left spread `a_L`.
        left: f64,
        /// Right spread `a_R`.
        right: f64,
        /// The shape `L = R` (14).
        shape: Shape<f64>,
    },
    /// `exp(−((s − c)/σ)²)`.
    Gaussian {
        /// Centre `c`.
        centre: f64,
        /// Width `σ`.
        width: f64,
    },
    /// `1 / (1 + exp(k (s − c)))`.
    SigmoidFalling {
        /// Midpoint `c`.
        centre: f64,
        /// Steepness `k`.
        slope: f64,
    },
    /// `1 / (1 + exp(−k (s − c)))`.
    SigmoidRising {
        /// Midpoint `c`.
        centre: f64,
        /// Steepness `k`.
        slope: f64,
    },
}

impl Label {
    /// The membership function in `T`, validated by its constructor.
    ///
    /// # Errors
    /// The constructor's errors (a non-finite centre, a spread, width or slope `≤ 0`, an invalid shape).
    pub fn membership<T: Real>(&self) -> Result<Membership<T>> {
        match *self {
            Label::Lr {
                centre,
                left,
                right,
                shape,
            } => Membership::lr(T::lit(centre), T::lit(left), T::lit(right), shape_in(shape)),
            Label::Gaussian { centre, width } => Membership::gaussian(T::lit(centre), T::lit(width)),
            Label::SigmoidFalling { centre, slope } => Membership::sigmoid_falling(T::lit(centre), T::lit(slope)),
            Label::SigmoidRising { centre, slope } => Membership::sigmoid_rising(T::lit(centre), T::lit(slope)),
        }
    }

    /// The label of a membership function, exactly.
    pub fn of<T: Real>(membership: &Membership<T>) -> Self {
        match *membership {
            Membership::Lr(set) => Label::Lr {
                centre: set.centre().to_f64(),
                left: set.left().to_f64(),
                right: set.right().to_f64(),
                shape: shape_out(set.shape()),
            },
            Membership::Gaussian { centre, width } => Label::Gaussian {
                centre: centre.to_f64(),
                width: width.to_f64(),
            },
            Membership::SigmoidFalling { centre, slope } => Label::SigmoidFalling {
                centre: centre.to_f64(),
                slope: slope.to_f64(),
            },
            Membership::SigmoidRising { centre, slope } => Label::SigmoidRising {
                centre: centre.to_f64(),
                slope: slope.to_f64(),
            },
        }
    }
}

/// The shape in `T` (rounded).
fn shape_in<T: Real>(shape: Shape<f64>) -> Shape<T> {
    map_shape(shape, T::lit)
}

/// The shape in `f64` (exact).
fn shape_out<T: Real>(shape: Shape<T>) -> Shape<f64> {
    map_shape(shape, T::to_f64)
}

/// The shape with `f` applied to each of its numbers.
fn map_shape<A, B>(shape: Shape<A>, f: impl Fn(A) -> B) -> Shape<B> {
    match shape {
        Shape::TypeI { b } => Shape::TypeI { b: f(b) },
        Shape::TypeII { b } => Shape::TypeII { b: f(b) },
        Shape::TypeIII { b } => Shape::TypeIII { b: f(b) },
        Shape::TypeIV { a3, a2, a1 } => Shape::TypeIV {
            a3: f(a3),
            a2: f(a2),
            a1: f(a1),
        },
    }
}

/// The settings in `T` (rounded).
fn settings_in<T: Real>(s: &Settings<f64>) -> Settings<T> {
    map_settings(s, T::lit)
}

/// The settings with `f` applied to each of their numbers.
fn map_settings<A: Copy, B>(s: &Settings<A>, f: impl Fn(A) -> B) -> Settings<B> {
    Settings {
        bounds: Bounds {
            centres: f(s.bounds.centres),
            spreads: f(s.bounds.spreads),
            credits: f(s.bounds.credits),
            boundary_layer: f(s.bounds.boundary_layer),
        },
        deadzone: f(s.deadzone),
        supervisor: match s.supervisor {
            Supervisor::SymmetricPositiveDefinite { delta } => {
                Supervisor::SymmetricPositiveDefinite { delta: f(delta) }
            }
            Supervisor::General {
                delta_diagonal,
                delta_singular,
            } => Supervisor::General {
                delta_diagonal: f(delta_diagonal),
                delta_singular: f(delta_singular),
            },
        },
        projection: s.projection,
        symmetric: s.symmetric,
        adapt_spreads: s.adapt_spreads,
    }
}

/// What building a design needs from a file, whichever way it is held (fixed arrays or parsed TOML).
trait Source {
    fn subsystems(&self) -> usize;
    fn order(&self) -> usize;
    fn shape(&self) -> Shape<f64>;
    fn alpha(&self, i: usize, k: usize) -> f64;
    fn riccati(&self, i: usize, row: usize, column: usize) -> f64;
    fn gain_centres(&self, i: usize) -> f64;
    fn gain_spreads(&self, i: usize) -> f64;
    fn gain_credits(&self, i: usize, j: usize) -> f64;
    fn settings(&self) -> Settings<f64>;
    fn rule_base<T: Real, K: Dim, L: Dim, M: Dim>(&self, i: usize) -> Result<GridRuleBase<T, K, L, M>>
    where
        DefaultAllocator: nalgebra::allocator::Allocator<K> + nalgebra::allocator::Allocator<L>;
}

/// The [`Source`] accessors of a file held in fields of the same names, fixed arrays or vectors alike.
macro_rules! source_fields {
    () => {
        fn shape(&self) -> Shape<f64> {
            self.shape
        }
        fn alpha(&self, i: usize, k: usize) -> f64 {
            self.alpha[i][k]
        }
        fn riccati(&self, i: usize, row: usize, column: usize) -> f64 {
            self.riccati[i][row][column]
        }
        fn gain_centres(&self, i: usize) -> f64 {
            self.gain_centres[i]
        }
        fn gain_spreads(&self, i: usize) -> f64 {
            self.gain_spreads[i]
        }
        fn gain_credits(&self, i: usize, j: usize) -> f64 {
            self.gain_credits[i][j]
        }
        fn settings(&self) -> Settings<f64> {
            self.settings
        }
    };
}

/// The design of `source` in `T` with the dimensions `N, P, K, L, M`, by [`Design::new`]: the one validation.
fn assemble<T, N, P, K, L, M, S>(source: &S) -> Result<Design<T, N, P, K, L, M>>
where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    S: Source,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    let n: N = dim("subsystems", source.subsystems())?;
    let p: P = dim("order", source.order())?;
    let mut rule_bases = OVector::<GridRuleBase<T, K, L, M>, N>::from_element_generic(n, U1, source.rule_base(0)?);
    for (i, rb) in rule_bases.iter_mut().enumerate().skip(1) {
        *rb = source.rule_base(i)?;
    }
    let alpha = OMatrix::<T, P, N>::from_fn_generic(p, n, |k, i| T::lit(source.alpha(i, k)));
    let riccati = OVector::<OMatrix<T, P, P>, N>::from_fn_generic(n, U1, |i, _| {
        OMatrix::from_fn_generic(p, p, |r, c| T::lit(source.riccati(i, r, c)))
    });
    let gains = Gains {
        centres: OVector::from_fn_generic(n, U1, |i, _| T::lit(source.gain_centres(i))),
        spreads: OVector::from_fn_generic(n, U1, |i, _| T::lit(source.gain_spreads(i))),
        credits: OMatrix::from_fn_generic(n, n, |i, j| T::lit(source.gain_credits(i, j))),
    };
    Design::new(
        rule_bases,
        shape_in(source.shape()),
        alpha,
        riccati,
        gains,
        settings_in(&source.settings()),
    )
}

/// The parameters of a file in `T`: `theta_c[i][j]`, `theta_a[i][j]` of subsystem `i` and rule `j`,
/// `omega[i][k][j]` the credit ω_ik of rule `j`, as fixed arrays or vectors.
fn parameters_of<T, N, M, R, W>(
    subsystems: usize,
    rules: usize,
    theta_c: &[R],
    theta_a: &[R],
    omega: &[W],
) -> Result<Parameters<T, N, M>>
where
    T: Real,
    R: AsRef<[f64]>,
    W: AsRef<[R]>,
    N: DimMul<N>,
    M: Dim,
    DefaultAllocator: nalgebra::allocator::Allocator<M, N> + nalgebra::allocator::Allocator<M, nalgebra::DimProd<N, N>>,
{
    let n: N = dim("parameters (subsystems)", subsystems)?;
    let m: M = dim("parameters (rules)", rules)?;
    let mut parameters = Parameters::zeros(n, m);
    fill_parameters(&mut parameters, theta_c, theta_a, omega);
    all_finite("theta_c", parameters.theta_c.iter())?;
    all_finite("theta_a", parameters.theta_a.iter())?;
    all_finite("omega", parameters.omega.iter())?;
    Ok(parameters)
}

/// Writes the parameters of a file into `parameters` of its sizes, in place (a firmware's stack is small).
fn fill_parameters<T, N, M, R, W>(parameters: &mut Parameters<T, N, M>, theta_c: &[R], theta_a: &[R], omega: &[W])
where
    T: Real,
    R: AsRef<[f64]>,
    W: AsRef<[R]>,
    N: DimMul<N>,
    M: Dim,
    DefaultAllocator: nalgebra::allocator::Allocator<M, N> + nalgebra::allocator::Allocator<M, nalgebra::DimProd<N, N>>,
{
    let (subsystems, rules) = (parameters.subsystems(), parameters.rules());
    for i in 0..subsystems {
        for j in 0..rules {
            if let Some(c) = parameters.theta_c.get_mut((j, i)) {
                *c = T::lit(theta_c[i].as_ref()[j]);
            }
            if let Some(a) = parameters.theta_a.get_mut((j, i)) {
                *a = T::lit(theta_a[i].as_ref()[j]);
            }
            for k in 0..subsystems {
                if let Some(w) = parameters.omega.get_mut((j, i * subsystems + k)) {
                    *w = T::lit(omega[i].as_ref()[k].as_ref()[j]);
                }
            }
        }
    }
}

/// One rule base as fixed arrays: `K` inputs, `L` labels in all (the first input's first).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RuleBaseData<const K: usize, const L: usize> {
    /// The state index each input reads.
    pub inputs: [usize; K],
    /// The number of labels of each input (they sum to `L`).
    pub counts: [usize; K],
    /// The labels, input by input.
    pub labels: [Label; L],
}

impl<const K: usize, const L: usize> RuleBaseData<K, L> {
    /// The rule base in `T` with the dimensions `K2, L2, M2` (`Const` sizes that match, or `Dyn`).
    ///
    /// # Errors
    /// [`Error::Dimension`] if the label counts do not sum to `L` or a fixed dimension does not match; the labels'
    /// and [`GridRuleBase::new`]'s errors.
    pub fn rule_base<T: Real, K2: Dim, L2: Dim, M2: Dim>(&self) -> Result<GridRuleBase<T, K2, L2, M2>>
    where
        DefaultAllocator: nalgebra::allocator::Allocator<K2> + nalgebra::allocator::Allocator<L2>,
    {
        let mut labels = [Membership::Gaussian {
            centre: T::zero(),
            width: T::one(),
        }; L];
        for (label, data) in labels.iter_mut().zip(self.labels.iter()) {
            *label = data.membership()?;
        }
        let total: usize = self.counts.iter().sum();
        if total != L {
            return Err(Error::Dimension {
                name: "labels (all inputs)",
                expected: L,
                found: total,
            });
        }
        let mut start = 0;
        let sets: [&[Membership<T>]; K] = core::array::from_fn(|k| {
            let set = labels.get(start..start + self.counts[k]).unwrap_or(&[]);
            start += self.counts[k];
            set
        });
        GridRuleBase::new(&self.inputs, &sets)
    }
}

/// A controller file as fixed arrays, with its sizes as const generics: `N` subsystems of order `P`, rule bases
/// of `K` inputs with `L` labels in all and `M` rules. No heap: a firmware holds it in a `static`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerData<const N: usize, const P: usize, const K: usize, const L: usize, const M: usize> {
    /// The rule base of each subsystem.
    pub rule_bases: [RuleBaseData<K, L>; N],
    /// The consequent shape.
    pub shape: Shape<f64>,
    /// Row `i` is α_i of (24).
    pub alpha: [[f64; P]; N],
    /// `P_i` of (35).
    pub riccati: [[[f64; P]; P]; N],
    /// `(R_i^(c))⁻¹`.
    pub gain_centres: [f64; N],
    /// `(R_i^(a))⁻¹`.
    pub gain_spreads: [f64; N],
    /// Entry `(i, j)` is `(R_i^(j))⁻¹`.
    pub gain_credits: [[f64; N]; N],
    /// Bounds, deadzone, supervisor, projection and the variant.
    pub settings: Settings<f64>,
    /// Row `i` is θc_i.
    pub theta_c: [[f64; M]; N],
    /// Row `i` is θa_i.
    pub theta_a: [[f64; M]; N],
    /// `omega[i][j]` is ω_ij.
    pub omega: [[[f64; M]; N]; N],
    /// Whether adaptation is frozen.
    pub frozen: bool,
    /// The running totals.
    pub counters: Counters,
}

impl<const N: usize, const P: usize, const K: usize, const L: usize, const M: usize> Source
    for ControllerData<N, P, K, L, M>
{
    fn subsystems(&self) -> usize {
        N
    }
    fn order(&self) -> usize {
        P
    }
    source_fields!();
    fn rule_base<T: Real, K2: Dim, L2: Dim, M2: Dim>(&self, i: usize) -> Result<GridRuleBase<T, K2, L2, M2>>
    where
        DefaultAllocator: nalgebra::allocator::Allocator<K2> + nalgebra::allocator::Allocator<L2>,
    {
        self.rule_bases
            .get(i)
            .ok_or(Error::Dimension {
                name: "rule bases",
                expected: N,
                found: i,
            })?
            .rule_base()
    }
}

impl<const N: usize, const P: usize, const K: usize, const L: usize, const M: usize> ControllerData<N, P, K, L, M>
where
    Const<N>: DimMul<Const<N>>,
    DefaultAllocator: ControllerAllocator<Const<N>, Const<P>, Const<K>, Const<L>, Const<M>>,
{
    /// The design in `T`, validated as [`Design::new`] validates.
    ///
    /// # Errors
    /// The errors of the labels, [`GridRuleBase::new`] and [`Design::new`].
    #[allow(clippy::type_complexity)]
    #[inline(never)] // Its temporaries stay out of the caller's frame: a firmware's stack is small.
    pub fn design<T: Real>(&self) -> Result<Design<T, Const<N>, Const<P>, Const<K>, Const<L>, Const<M>>> {
        assemble(self)
    }

    /// The learned parameters in `T`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] naming the block with a NaN or infinity.
    #[inline(never)]
    pub fn parameters<T: Real>(&self) -> Result<Parameters<T, Const<N>, Const<M>>> {
        parameters_of(N, M, &self.theta_c, &self.theta_a, &self.omega)
    }

    /// The controller in `T`: the design, the parameters, whether frozen and the counters.
    ///
    /// # Errors
    /// As [`Self::design`] and [`Controller::new`].
    #[allow(clippy::type_complexity)]
    pub fn controller<T: Real>(&self) -> Result<Controller<T, Const<N>, Const<P>, Const<K>, Const<L>, Const<M>>> {
        // Filled in place: each copy of the parameters or of a controller costs a firmware its size in stack.
        let mut built = Controller::with_parameters(self.design()?, |theta| {
            fill_parameters(theta, &self.theta_c, &self.theta_a, &self.omega);
            Ok(())
        });
        if let Ok(controller) = built.as_mut() {
            controller.freeze(self.frozen);
            controller.set_counters(self.counters);
        }
        built
    }
}

#[cfg(feature = "design-file")]
pub use file::{DesignFile, DynController, DynDesign, FileError};

#[cfg(feature = "design-file")]
mod file {
    //! Reading and writing the TOML text (std).

    use alloc::format;
    use alloc::string::{String, ToString};
    use alloc::vec::Vec;
    use core::fmt::{self, Write};

    use nalgebra::{DefaultAllocator, Dim, DimMul, Dyn};
    use serde::Deserialize;

    use super::{FORMAT, Label, Source, VERSION, assemble, map_settings, parameters_of, shape_out};
    use crate::adaptation::{Bounds, Projection};
    use crate::controller::{Controller, Counters};
    use crate::design::{Design, Settings};
    use crate::dims::ControllerAllocator;
    use crate::error::Error;
    use crate::membership::{Membership, Shape};
    use crate::parameters::Parameters;
    use crate::real::Real;
    use crate::rule_base::GridRuleBase;
    use crate::supervisor::Supervisor;

    /// A design with runtime sizes.
    pub type DynDesign<T> = Design<T, Dyn, Dyn, Dyn, Dyn, Dyn>;
    /// A controller with runtime sizes.
    pub type DynController<T> = Controller<T, Dyn, Dyn, Dyn, Dyn, Dyn>;

    /// Why a design file could not be read, written or used; every variant names the key.
    #[derive(Clone, Debug, PartialEq)]
    #[non_exhaustive]
    pub enum FileError {
        /// The file could not be read or written.
        Io {
            /// The path.
            path: String,
            /// The system's message.
            message: String,
        },
        /// Not TOML, or an unknown key, a missing key or a value of the wrong type: the parser's message names
        /// the key, with its line and column.
        Syntax(String),
        /// `format` or `version` is not one this crate reads.
        Format {
            /// `format` or `version`.
            key: &'static str,
            /// The value found.
            found: String,
            /// The value expected.
            expected: String,
        },
        /// A list of the wrong length.
        Size {
            /// The key, e.g. `alpha[1]`.
            key: String,
            /// The length needed.
            expected: usize,
            /// The length found.
            found: usize,
        },
        /// A value the design rejects, with the design's own error.
        Invalid {
            /// The key, e.g. `rule_base[0].labels[1][2]` or `gains.credits`.
            key: String,
            /// What is wrong and what is allowed.
            error: Error,
        },
        /// A section a controller needs is absent: the file holds a design only.
        Missing(&'static str),
    }

    impl fmt::Display for FileError {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            match self {
                FileError::Io { path, message } => write!(f, "{path}: {message}"),
                FileError::Syntax(message) => write!(f, "design file: {message}"),
                FileError::Format { key, found, expected } => {
                    write!(f, "design file: `{key}` is {found}, expected {expected}")
                }
                FileError::Size { key, expected, found } => {
                    write!(f, "design file: `{key}` has {found} entries, expected {expected}")
                }
                FileError::Invalid { key, error } => write!(f, "design file: `{key}`: {error}"),
                FileError::Missing(key) => write!(
                    f,
                    "design file: `[{key}]` is missing: the file holds a design, not a controller"
                ),
            }
        }
    }

    impl std::error::Error for FileError {}

    fn invalid(key: impl Into<String>) -> impl FnOnce(Error) -> FileError {
        let key = key.into();
        move |error| FileError::Invalid { key, error }
    }

    /// The file's key for an error of [`Design::new`] or [`Controller::new`], from the parameter it names.
    fn key_of(error: &Error) -> String {
        let name = match *error {
            Error::NonFinite(name) | Error::NonPositive(name) => name,
            Error::OutOfRange { name, .. } | Error::Dimension { name, .. } => name,
            Error::Inconsistent(why) if why.contains("symmetric") => "symmetric",
            Error::Inconsistent(why) if why.contains("Riccati") => "riccati",
            Error::Inconsistent(why) if why.contains("TYPE IV") => "shape",
            _ => "design",
        };
        let key = match name {
            "gain on theta_c" => "gains.centres",
            "gain on theta_a" | "gains.spreads (subsystems)" => "gains.spreads",
            "gain on omega" | "gains.credits (subsystems)" => "gains.credits",
            "bound on theta_c" => "bounds.centres",
            "bound on theta_a" => "bounds.spreads",
            "bound on omega" => "bounds.credits",
            "boundary layer eps*" => "bounds.boundary_layer",
            "deadzone d0" => "deadzone",
            "supervisor delta" => "supervisor.delta",
            "supervisor delta_diagonal" => "supervisor.delta_diagonal",
            "supervisor delta_singular" => "supervisor.delta_singular",
            "theta_c" | "theta_a" | "omega" => return format!("parameters.{name}"),
            _ if name.starts_with("shape") || name.contains("TYPE IV") => "shape",
            _ if name.starts_with("riccati") => "riccati",
            _ if name.starts_with("rule base") || name.starts_with("rules") => "rule_base",
            _ => name,
        };
        key.to_string()
    }

    #[derive(Deserialize)]
    struct Header {
        format: Option<toml::Value>,
        version: Option<toml::Value>,
    }

    #[derive(Clone, Debug, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct Spec {
        format: String,
        version: u32,
        subsystems: usize,
        order: usize,
        shape: ShapeSpec,
        alpha: Vec<Vec<f64>>,
        riccati: Vec<Vec<Vec<f64>>>,
        deadzone: f64,
        projection: ProjectionSpec,
        symmetric: bool,
        adapt_spreads: bool,
        gains: GainsSpec,
        bounds: BoundsSpec,
        supervisor: SupervisorSpec,
        rule_base: Vec<RuleBaseSpec>,
        parameters: Option<ParametersSpec>,
        state: Option<StateSpec>,
    }

    #[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
    #[serde(tag = "kind", deny_unknown_fields)]
    enum ShapeSpec {
        #[serde(rename = "type_i")]
        TypeI { b: f64 },
        #[serde(rename = "type_ii")]
        TypeII { b: f64 },
        #[serde(rename = "type_iii")]
        TypeIII { b: f64 },
        #[serde(rename = "type_iv")]
        TypeIV { a3: f64, a2: f64, a1: f64 },
    }

    impl ShapeSpec {
        fn shape(self) -> Shape<f64> {
            match self {
                ShapeSpec::TypeI { b } => Shape::TypeI { b },
                ShapeSpec::TypeII { b } => Shape::TypeII { b },
                ShapeSpec::TypeIII { b } => Shape::TypeIII { b },
                ShapeSpec::TypeIV { a3, a2, a1 } => Shape::TypeIV { a3, a2, a1 },
            }
        }
    }

    #[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
    #[serde(rename_all = "snake_case")]
    enum ProjectionSpec {
        Componentwise,
        Radial,
    }

    #[derive(Clone, Debug, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct GainsSpec {
        centres: Vec<f64>,
        spreads: Vec<f64>,
        credits: Vec<Vec<f64>>,
    }

    #[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct BoundsSpec {
        centres: f64,
        spreads: f64,
        credits: f64,
        boundary_layer: f64,
    }

    #[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
    #[serde(tag = "kind", deny_unknown_fields)]
    enum SupervisorSpec {
        #[serde(rename = "spd")]
        Spd { delta: f64 },
        #[serde(rename = "general")]
        General { delta_diagonal: f64, delta_singular: f64 },
    }

    #[derive(Clone, Debug, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct RuleBaseSpec {
        inputs: Vec<usize>,
        labels: Vec<Vec<LabelSpec>>,
    }

    #[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
    #[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
    enum LabelSpec {
        Lr {
            centre: f64,
            left: f64,
            right: f64,
            shape: ShapeSpec,
        },
        Gaussian {
            centre: f64,
            width: f64,
        },
        SigmoidFalling {
            centre: f64,
            slope: f64,
        },
        SigmoidRising {
            centre: f64,
            slope: f64,
        },
    }

    impl LabelSpec {
        fn label(self) -> Label {
            match self {
                LabelSpec::Lr {
                    centre,
                    left,
                    right,
                    shape,
                } => Label::Lr {
                    centre,
                    left,
                    right,
                    shape: shape.shape(),
                },
                LabelSpec::Gaussian { centre, width } => Label::Gaussian { centre, width },
                LabelSpec::SigmoidFalling { centre, slope } => Label::SigmoidFalling { centre, slope },
                LabelSpec::SigmoidRising { centre, slope } => Label::SigmoidRising { centre, slope },
            }
        }
    }

    #[derive(Clone, Debug, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct ParametersSpec {
        theta_c: Vec<Vec<f64>>,
        theta_a: Vec<Vec<f64>>,
        omega: Vec<Vec<Vec<f64>>>,
    }

    #[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct StateSpec {
        frozen: bool,
        counters: CountersSpec,
    }

    #[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct CountersSpec {
        steps: u64,
        adaptations: u64,
        deadzone: u64,
        supervisor_interventions: u64,
        projections: u64,
        /// Counted only with input limits or missing measurements (`nfcore::StepOptions`); absent means 0.
        #[serde(default)]
        saturated: u64,
        #[serde(default)]
        missing: u64,
    }

    /// A design file, read and validated: a design, and for a controller file the learned parameters, whether
    /// adaptation is frozen and the counters.
    #[derive(Clone, Debug, PartialEq)]
    pub struct DesignFile {
        subsystems: usize,
        order: usize,
        shape: Shape<f64>,
        alpha: Vec<Vec<f64>>,
        riccati: Vec<Vec<Vec<f64>>>,
        gain_centres: Vec<f64>,
        gain_spreads: Vec<f64>,
        gain_credits: Vec<Vec<f64>>,
        settings: Settings<f64>,
        /// `(inputs, labels of each input)`, one entry or one per subsystem.
        rule_bases: Vec<(Vec<usize>, Vec<Vec<Label>>)>,
        learned: Option<Learned>,
    }

    #[derive(Clone, Debug, PartialEq)]
    struct Learned {
        theta_c: Vec<Vec<f64>>,
        theta_a: Vec<Vec<f64>>,
        omega: Vec<Vec<Vec<f64>>>,
        frozen: bool,
        counters: Counters,
    }

    fn length(key: impl Into<String>, expected: usize, found: usize) -> Result<(), FileError> {
        if expected == found {
            Ok(())
        } else {
            Err(FileError::Size {
                key: key.into(),
                expected,
                found,
            })
        }
    }

    /// Every row of `rows` (named `key`) has `columns` entries, and there are `count` rows.
    fn matrix<T>(key: &str, rows: &[Vec<T>], count: usize, columns: usize) -> Result<(), FileError> {
        length(key, count, rows.len())?;
        for (i, row) in rows.iter().enumerate() {
            length(format!("{key}[{i}]"), columns, row.len())?;
        }
        Ok(())
    }

    impl Source for DesignFile {
        fn subsystems(&self) -> usize {
            self.subsystems
        }
        fn order(&self) -> usize {
            self.order
        }
        source_fields!();
        fn rule_base<T: Real, K: Dim, L: Dim, M: Dim>(&self, i: usize) -> crate::Result<GridRuleBase<T, K, L, M>>
        where
            DefaultAllocator: nalgebra::allocator::Allocator<K> + nalgebra::allocator::Allocator<L>,
        {
            let (inputs, labels) = &self.rule_bases[if self.rule_bases.len() == 1 { 0 } else { i }];
            let sets = labels
                .iter()
                .map(|set| {
                    set.iter()
                        .map(Label::membership)
                        .collect::<crate::Result<Vec<Membership<T>>>>()
                })
                .collect::<crate::Result<Vec<_>>>()?;
            let slices: Vec<&[Membership<T>]> = sets.iter().map(Vec::as_slice).collect();
            GridRuleBase::new(inputs, &slices)
        }
    }

    impl DesignFile {
        /// Reads and validates the text of a design or controller file.
        ///
        /// # Errors
        /// [`FileError::Syntax`] for text that is not TOML, an unknown or missing key or a value of the wrong
        /// type; [`FileError::Format`] for another `format` or `version`; [`FileError::Size`] for a list of the
        /// wrong length; [`FileError::Invalid`] for values the design or the controller rejects.
        pub fn parse(text: &str) -> Result<Self, FileError> {
            let header: Header = toml::from_str(text).map_err(|e| FileError::Syntax(e.to_string()))?;
            let found = |value: Option<toml::Value>| value.map_or_else(|| "missing".to_string(), |v| v.to_string());
            match header.format {
                Some(toml::Value::String(ref format)) if format == FORMAT => {}
                other => {
                    return Err(FileError::Format {
                        key: "format",
                        found: found(other),
                        expected: format!("\"{FORMAT}\""),
                    });
                }
            }
            match header.version {
                Some(toml::Value::Integer(version)) if version == i64::from(VERSION) => {}
                other => {
                    return Err(FileError::Format {
                        key: "version",
                        found: found(other),
                        expected: format!("{VERSION} (the version this build reads)"),
                    });
                }
            }
            let spec: Spec = toml::from_str(text).map_err(|e| FileError::Syntax(e.to_string()))?;
            Self::from_spec(spec)
        }

        /// Reads and validates the file at `path`.
        ///
        /// # Errors
        /// [`FileError::Io`] if it cannot be read; as [`Self::parse`].
        pub fn read(path: impl AsRef<std::path::Path>) -> Result<Self, FileError> {
            let path = path.as_ref();
            let text = std::fs::read_to_string(path).map_err(|e| FileError::Io {
                path: path.display().to_string(),
                message: e.to_string(),
            })?;
            Self::parse(&text)
        }

        /// Writes [`Self::to_toml`] to `path`.
        ///
        /// # Errors
        /// [`FileError::Io`] if it cannot be written.
        pub fn write(&self, path: impl AsRef<std::path::Path>) -> Result<(), FileError> {
            let path = path.as_ref();
            std::fs::write(path, self.to_toml()).map_err(|e| FileError::Io {
                path: path.display().to_string(),
                message: e.to_string(),
            })
        }

        fn from_spec(spec: Spec) -> Result<Self, FileError> {
            let (n, p) = (spec.subsystems, spec.order);
            if n == 0 {
                return Err(invalid("subsystems")(Error::NonPositive("subsystems")));
            }
            if p == 0 {
                return Err(invalid("order")(Error::NonPositive("order")));
            }
            matrix("alpha", &spec.alpha, n, p)?;
            length("riccati", n, spec.riccati.len())?;
            for (i, pm) in spec.riccati.iter().enumerate() {
                matrix(&format!("riccati[{i}]"), pm, p, p)?;
            }
            length("gains.centres", n, spec.gains.centres.len())?;
            length("gains.spreads", n, spec.gains.spreads.len())?;
            matrix("gains.credits", &spec.gains.credits, n, n)?;
            if spec.rule_base.len() != 1 {
                length("rule_base", n, spec.rule_base.len())?;
            }
            let b = spec.bounds;
            let bounds = Bounds {
                centres: b.centres,
                spreads: b.spreads,
                credits: b.credits,
                boundary_layer: b.boundary_layer,
            };
            let supervisor = match spec.supervisor {
                SupervisorSpec::Spd { delta } => Supervisor::SymmetricPositiveDefinite { delta },
                SupervisorSpec::General {
                    delta_diagonal,
                    delta_singular,
                } => Supervisor::General {
                    delta_diagonal,
                    delta_singular,
                },
            };
            let mut rule_bases = Vec::with_capacity(spec.rule_base.len());
            for (r, rb) in spec.rule_base.iter().enumerate() {
                length(format!("rule_base[{r}].labels"), rb.inputs.len(), rb.labels.len())?;
                let mut sets = Vec::with_capacity(rb.labels.len());
                for (k, set) in rb.labels.iter().enumerate() {
                    let mut labels = Vec::with_capacity(set.len());
                    for (l, label) in set.iter().enumerate() {
                        let label = label.label();
                        label
                            .membership::<f64>()
                            .map_err(invalid(format!("rule_base[{r}].labels[{k}][{l}]")))?;
                        labels.push(label);
                    }
                    sets.push(labels);
                }
                rule_bases.push((rb.inputs.clone(), sets));
            }
            let file = DesignFile {
                subsystems: n,
                order: p,
                shape: spec.shape.shape(),
                alpha: spec.alpha,
                riccati: spec.riccati,
                gain_centres: spec.gains.centres,
                gain_spreads: spec.gains.spreads,
                gain_credits: spec.gains.credits,
                settings: Settings {
                    bounds,
                    deadzone: spec.deadzone,
                    supervisor,
                    projection: match spec.projection {
                        ProjectionSpec::Componentwise => Projection::Componentwise,
                        ProjectionSpec::Radial => Projection::Radial,
                    },
                    symmetric: spec.symmetric,
                    adapt_spreads: spec.adapt_spreads,
                },
                rule_bases,
                learned: None,
            };
            for r in 0..file.rule_bases.len() {
                file.rule_base::<f64, Dyn, Dyn, Dyn>(r)
                    .map_err(invalid(format!("rule_base[{r}]")))?;
            }
            // The one validation of a design: building it.
            let design: DynDesign<f64> = file.design()?;
            let learned = match (spec.parameters, spec.state) {
                (None, None) => None,
                (Some(_), None) => return Err(FileError::Missing("state")),
                (None, Some(_)) => return Err(FileError::Missing("parameters")),
                (Some(parameters), Some(state)) => {
                    let m = design.rules();
                    matrix("parameters.theta_c", &parameters.theta_c, n, m)?;
                    matrix("parameters.theta_a", &parameters.theta_a, n, m)?;
                    length("parameters.omega", n, parameters.omega.len())?;
                    for (i, row) in parameters.omega.iter().enumerate() {
                        matrix(&format!("parameters.omega[{i}]"), row, n, m)?;
                    }
                    let c = state.counters;
                    Some(Learned {
                        theta_c: parameters.theta_c,
                        theta_a: parameters.theta_a,
                        omega: parameters.omega,
                        frozen: state.frozen,
                        counters: Counters {
                            steps: c.steps,
                            adaptations: c.adaptations,
                            deadzone: c.deadzone,
                            supervisor_interventions: c.supervisor_interventions,
                            projections: c.projections,
                            saturated: c.saturated,
                            missing: c.missing,
                        },
                    })
                }
            };
            let file = DesignFile { learned, ..file };
            if file.learned.is_some() {
                let _: DynController<f64> = file.controller()?;
            }
            Ok(file)
        }

        /// The file of a design (no learned state).
        pub fn of_design<T, N, P, K, L, M>(design: &Design<T, N, P, K, L, M>) -> Self
        where
            T: Real,
            N: DimMul<N>,
            P: Dim,
            K: Dim,
            L: Dim,
            M: Dim,
            DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
        {
            let (n, p) = (design.subsystems(), design.order());
            let count = if design.shared_rule_base() { 1 } else { n };
            let rule_bases = (0..count)
                .filter_map(|i| design.rule_base(i))
                .map(|rb| {
                    let inputs = (0..rb.inputs()).filter_map(|k| rb.input_index(k)).collect();
                    let labels = (0..rb.inputs())
                        .map(|k| rb.labels(k).unwrap_or(&[]).iter().map(Label::of).collect())
                        .collect();
                    (inputs, labels)
                })
                .collect();
            let g = design.gains();
            DesignFile {
                subsystems: n,
                order: p,
                shape: shape_out(design.shape()),
                alpha: (0..n)
                    .map(|i| (0..p).map(|k| design.alpha()[(k, i)].to_f64()).collect())
                    .collect(),
                riccati: (0..n)
                    .map(|i| {
                        let pm = design.riccati(i);
                        (0..p)
                            .map(|r| (0..p).map(|c| pm.map_or(f64::NAN, |pm| pm[(r, c)].to_f64())).collect())
                            .collect()
                    })
                    .collect(),
                gain_centres: g.centres.iter().map(|v| v.to_f64()).collect(),
                gain_spreads: g.spreads.iter().map(|v| v.to_f64()).collect(),
                gain_credits: (0..n)
                    .map(|i| (0..n).map(|j| g.credits[(i, j)].to_f64()).collect())
                    .collect(),
                settings: map_settings(&design.settings(), T::to_f64),
                rule_bases,
                learned: None,
            }
        }

        /// The file of a controller: its design, parameters, whether frozen and its counters.
        pub fn of_controller<T, N, P, K, L, M>(controller: &Controller<T, N, P, K, L, M>) -> Self
        where
            T: Real,
            N: DimMul<N>,
            P: Dim,
            K: Dim,
            L: Dim,
            M: Dim,
            DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
        {
            let parameters = controller.parameters();
            let (n, m) = (parameters.subsystems(), parameters.rules());
            let rows = |matrix: &nalgebra::OMatrix<T, M, N>| -> Vec<Vec<f64>> {
                (0..n)
                    .map(|i| (0..m).map(|j| matrix[(j, i)].to_f64()).collect())
                    .collect()
            };
            let omega = (0..n)
                .map(|i| {
                    (0..n)
                        .map(|k| {
                            parameters
                                .credits(i, k)
                                .map_or_else(Vec::new, |c| c.iter().map(|v| v.to_f64()).collect())
                        })
                        .collect()
                })
                .collect();
            DesignFile {
                learned: Some(Learned {
                    theta_c: rows(&parameters.theta_c),
                    theta_a: rows(&parameters.theta_a),
                    omega,
                    frozen: controller.frozen(),
                    counters: controller.counters(),
                }),
                ..Self::of_design(controller.design())
            }
        }

        /// The number of subsystems `n`.
        pub fn subsystems(&self) -> usize {
            self.subsystems
        }

        /// The relative degree `p`.
        pub fn order(&self) -> usize {
            self.order
        }

        /// The inputs `K` of the rule base of subsystem `i` (`None` for `i ≥ n`).
        pub fn inputs(&self, i: usize) -> Option<usize> {
            self.rule_base_of(i).map(|(inputs, _)| inputs.len())
        }

        /// The labels `L` in all of the rule base of subsystem `i`.
        pub fn labels(&self, i: usize) -> Option<usize> {
            self.rule_base_of(i).map(|(_, sets)| sets.iter().map(Vec::len).sum())
        }

        /// The number of rules `m`.
        pub fn rules(&self) -> usize {
            self.rule_bases
                .first()
                .map_or(0, |(_, sets)| sets.iter().map(Vec::len).product())
        }

        /// Whether the file holds a controller's learned state (a controller file).
        pub fn is_controller(&self) -> bool {
            self.learned.is_some()
        }

        fn rule_base_of(&self, i: usize) -> Option<&(Vec<usize>, Vec<Vec<Label>>)> {
            if i >= self.subsystems {
                None
            } else {
                self.rule_bases.get(if self.rule_bases.len() == 1 { 0 } else { i })
            }
        }

        /// The design in `T` with the dimensions `N, P, K, L, M`: `Dyn`, or `Const` sizes equal to the file's.
        ///
        /// # Errors
        /// [`FileError::Invalid`] naming `subsystems`, `order`, `rule_base` for a fixed size other than the file's;
        /// the design's errors for a value `T` cannot hold (e.g. beyond `f32`'s range).
        pub fn design<T, N, P, K, L, M>(&self) -> Result<Design<T, N, P, K, L, M>, FileError>
        where
            T: Real,
            N: DimMul<N>,
            P: Dim,
            K: Dim,
            L: Dim,
            M: Dim,
            DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
        {
            assemble(self).map_err(|error| FileError::Invalid {
                key: key_of(&error),
                error,
            })
        }

        /// The learned parameters in `T`.
        ///
        /// # Errors
        /// [`FileError::Missing`] for a design file; [`FileError::Invalid`] for a fixed size other than the file's
        /// or a value `T` cannot hold.
        pub fn parameters<T, N, M>(&self) -> Result<Parameters<T, N, M>, FileError>
        where
            T: Real,
            N: DimMul<N>,
            M: Dim,
            DefaultAllocator:
                nalgebra::allocator::Allocator<M, N> + nalgebra::allocator::Allocator<M, nalgebra::DimProd<N, N>>,
        {
            let learned = self.learned.as_ref().ok_or(FileError::Missing("parameters"))?;
            parameters_of(
                self.subsystems,
                self.rules(),
                &learned.theta_c,
                &learned.theta_a,
                &learned.omega,
            )
            .map_err(|error| FileError::Invalid {
                key: key_of(&error),
                error,
            })
        }

        /// The controller in `T`: the design, the learned parameters, whether frozen and the counters.
        ///
        /// # Errors
        /// As [`Self::design`] and [`Self::parameters`], and [`Controller::new`]'s errors (a parameter outside
        /// the box M, credits that are not symmetric in the symmetric variant).
        pub fn controller<T, N, P, K, L, M>(&self) -> Result<Controller<T, N, P, K, L, M>, FileError>
        where
            T: Real,
            N: DimMul<N>,
            P: Dim,
            K: Dim,
            L: Dim,
            M: Dim,
            DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
        {
            let learned = self.learned.as_ref().ok_or(FileError::Missing("parameters"))?;
            let mut controller =
                Controller::new(self.design()?, self.parameters()?).map_err(|error| FileError::Invalid {
                    key: match key_of(&error).as_str() {
                        key if key.starts_with("parameters") => key.to_string(),
                        _ => "parameters".to_string(),
                    },
                    error,
                })?;
            controller.freeze(learned.frozen);
            controller.set_counters(learned.counters);
            Ok(controller)
        }

        /// The file's text: the layout of the module documentation, floats in shortest round-trip form.
        pub fn to_toml(&self) -> String {
            let mut out = String::new();
            // Writing to a String cannot fail.
            let _ = self.write_toml(&mut out);
            out
        }

        fn write_toml(&self, out: &mut String) -> fmt::Result {
            let s = &self.settings;
            writeln!(out, "format = \"{FORMAT}\"")?;
            writeln!(out, "version = {VERSION}")?;
            writeln!(out, "subsystems = {}", self.subsystems)?;
            writeln!(out, "order = {}", self.order)?;
            writeln!(out, "shape = {}", shape_toml(self.shape))?;
            writeln!(out, "alpha = {}", list(&self.alpha, |row| list(row, num)))?;
            writeln!(
                out,
                "riccati = {}",
                list(&self.riccati, |pm| list(pm, |row| list(row, num)))
            )?;
            writeln!(out, "deadzone = {}", num(&s.deadzone))?;
            let projection = match s.projection {
                Projection::Componentwise => "componentwise",
                Projection::Radial => "radial",
            };
            writeln!(out, "projection = \"{projection}\"")?;
            writeln!(out, "symmetric = {}", s.symmetric)?;
            writeln!(out, "adapt_spreads = {}", s.adapt_spreads)?;
            writeln!(out, "\n[gains]")?;
            writeln!(out, "centres = {}", list(&self.gain_centres, num))?;
            writeln!(out, "spreads = {}", list(&self.gain_spreads, num))?;
            writeln!(out, "credits = {}", list(&self.gain_credits, |row| list(row, num)))?;
            writeln!(out, "\n[bounds]")?;
            writeln!(out, "centres = {}", num(&s.bounds.centres))?;
            writeln!(out, "spreads = {}", num(&s.bounds.spreads))?;
            writeln!(out, "credits = {}", num(&s.bounds.credits))?;
            writeln!(out, "boundary_layer = {}", num(&s.bounds.boundary_layer))?;
            writeln!(out, "\n[supervisor]")?;
            match s.supervisor {
                Supervisor::SymmetricPositiveDefinite { delta } => {
                    writeln!(out, "kind = \"spd\"\ndelta = {}", num(&delta))?;
                }
                Supervisor::General {
                    delta_diagonal,
                    delta_singular,
                } => writeln!(
                    out,
                    "kind = \"general\"\ndelta_diagonal = {}\ndelta_singular = {}",
                    num(&delta_diagonal),
                    num(&delta_singular)
                )?,
            }
            for (inputs, sets) in &self.rule_bases {
                writeln!(out, "\n[[rule_base]]")?;
                writeln!(out, "inputs = {}", list(inputs, |i| i.to_string()))?;
                writeln!(out, "labels = [")?;
                for set in sets {
                    writeln!(out, "    [")?;
                    for label in set {
                        writeln!(out, "        {},", label_toml(label))?;
                    }
                    writeln!(out, "    ],")?;
                }
                writeln!(out, "]")?;
            }
            if let Some(learned) = &self.learned {
                writeln!(out, "\n[parameters]")?;
                writeln!(out, "theta_c = {}", list(&learned.theta_c, |row| list(row, num)))?;
                writeln!(out, "theta_a = {}", list(&learned.theta_a, |row| list(row, num)))?;
                writeln!(
                    out,
                    "omega = {}",
                    list(&learned.omega, |row| list(row, |r| list(r, num)))
                )?;
                let c = learned.counters;
                writeln!(out, "\n[state]")?;
                writeln!(out, "frozen = {}", learned.frozen)?;
                // The counters of the step options only when they counted something, so that files of controllers
                // that never used them stay as they were.
                let extensions = if c.saturated > 0 || c.missing > 0 {
                    format!(", saturated = {}, missing = {}", c.saturated, c.missing)
                } else {
                    String::new()
                };
                writeln!(
                    out,
                    "counters = {{ steps = {}, adaptations = {}, deadzone = {}, supervisor_interventions = {}, \
                     projections = {}{extensions} }}",
                    c.steps, c.adaptations, c.deadzone, c.supervisor_interventions, c.projections
                )?;
            }
            Ok(())
        }

        /// Rust source for a firmware's build script: `pub static NAME: ControllerData<N, P, K, L, M> = …;`, the
        /// controller file as fixed-size data, with the sizes as `pub const NAME_SUBSYSTEMS` …`NAME_RULES`.
        ///
        /// # Errors
        /// [`FileError::Missing`] for a design file (the firmware needs the initial parameters);
        /// [`FileError::Size`] if the subsystems' rule bases differ in inputs or labels (fixed sizes need one).
        pub fn to_rust(&self, name: &str) -> Result<String, FileError> {
            let learned = self.learned.as_ref().ok_or(FileError::Missing("parameters"))?;
            let (n, p, m) = (self.subsystems, self.order, self.rules());
            let (k, l) = (self.inputs(0).unwrap_or(0), self.labels(0).unwrap_or(0));
            for i in 1..n {
                length(format!("rule_base[{i}] (inputs)"), k, self.inputs(i).unwrap_or(0))?;
                length(format!("rule_base[{i}] (labels)"), l, self.labels(i).unwrap_or(0))?;
            }
            let s = &self.settings;
            let path = "nfcore::design_file";
            let array = |values: &[f64]| list(values, num);
            let rule_bases = list(&(0..n).collect::<Vec<_>>(), |&i| {
                let (inputs, sets) = self
                    .rule_base_of(i)
                    .map_or((&[][..], &[][..]), |(a, b)| (&a[..], &b[..]));
                format!(
                    "{path}::RuleBaseData {{ inputs: {}, counts: {}, labels: {} }}",
                    list(inputs, |i| i.to_string()),
                    list(sets, |set| set.len().to_string()),
                    list(&sets.iter().flatten().collect::<Vec<_>>(), |label| label_rust(label))
                )
            });
            let supervisor = match s.supervisor {
                Supervisor::SymmetricPositiveDefinite { delta } => {
                    format!(
                        "nfcore::Supervisor::SymmetricPositiveDefinite {{ delta: {} }}",
                        num(&delta)
                    )
                }
                Supervisor::General {
                    delta_diagonal,
                    delta_singular,
                } => format!(
                    "nfcore::Supervisor::General {{ delta_diagonal: {}, delta_singular: {} }}",
                    num(&delta_diagonal),
                    num(&delta_singular)
                ),
            };
            let c = learned.counters;
            let upper = name.to_uppercase();
            Ok(format!(
                "/// Subsystems `n` of [`{upper}`].\npub const {upper}_SUBSYSTEMS: usize = {n};\n\
                 /// Order `p` of [`{upper}`].\npub const {upper}_ORDER: usize = {p};\n\
                 /// Rule inputs `K` of [`{upper}`].\npub const {upper}_INPUTS: usize = {k};\n\
                 /// Labels `L` in all of [`{upper}`].\npub const {upper}_LABELS: usize = {l};\n\
                 /// Rules `m` of [`{upper}`].\npub const {upper}_RULES: usize = {m};\n\
                 /// The controller file, as fixed-size data.\n\
                 pub static {upper}: {path}::ControllerData<{n}, {p}, {k}, {l}, {m}> = {path}::ControllerData {{\n\
                 rule_bases: {rule_bases},\nshape: {shape},\nalpha: {alpha},\nriccati: {riccati},\n\
                 gain_centres: {gc},\ngain_spreads: {gs},\ngain_credits: {gk},\n\
                 settings: nfcore::Settings {{ bounds: nfcore::Bounds {{ centres: {bc}, spreads: {bs}, credits: {bk}, \
                 boundary_layer: {bl} }}, deadzone: {dz}, supervisor: {supervisor}, projection: \
                 nfcore::Projection::{projection:?}, symmetric: {sym}, adapt_spreads: {asp} }},\n\
                 theta_c: {tc},\ntheta_a: {ta},\nomega: {om},\nfrozen: {frozen},\n\
                 counters: nfcore::Counters {{ steps: {cs}, adaptations: {ca}, deadzone: {cd}, \
                 supervisor_interventions: {ci}, projections: {cp}, saturated: {cx}, missing: {cm} }},\n}};\n",
                shape = shape_rust(self.shape),
                alpha = list(&self.alpha, |row| array(row)),
                riccati = list(&self.riccati, |pm| list(pm, |row| array(row))),
                gc = array(&self.gain_centres),
                gs = array(&self.gain_spreads),
                gk = list(&self.gain_credits, |row| array(row)),
                bc = num(&s.bounds.centres),
                bs = num(&s.bounds.spreads),
                bk = num(&s.bounds.credits),
                bl = num(&s.bounds.boundary_layer),
                dz = num(&s.deadzone),
                projection = s.projection,
                sym = s.symmetric,
                asp = s.adapt_spreads,
                tc = list(&learned.theta_c, |row| array(row)),
                ta = list(&learned.theta_a, |row| array(row)),
                om = list(&learned.omega, |row| list(row, |r| array(r))),
                frozen = learned.frozen,
                cs = c.steps,
                ca = c.adaptations,
                cd = c.deadzone,
                ci = c.supervisor_interventions,
                cp = c.projections,
                cx = c.saturated,
                cm = c.missing,
            ))
        }
    }

    /// A float in its shortest round-trip form, valid in TOML and in Rust (`100.0`, `0.1`, `1e-10`).
    fn num(value: &f64) -> String {
        format!("{value:?}")
    }

    fn list<T>(values: &[T], item: impl Fn(&T) -> String) -> String {
        let items: Vec<String> = values.iter().map(item).collect();
        format!("[{}]", items.join(", "))
    }

    fn shape_toml(shape: Shape<f64>) -> String {
        match shape {
            Shape::TypeI { b } => format!("{{ kind = \"type_i\", b = {} }}", num(&b)),
            Shape::TypeII { b } => format!("{{ kind = \"type_ii\", b = {} }}", num(&b)),
            Shape::TypeIII { b } => format!("{{ kind = \"type_iii\", b = {} }}", num(&b)),
            Shape::TypeIV { a3, a2, a1 } => format!(
                "{{ kind = \"type_iv\", a3 = {}, a2 = {}, a1 = {} }}",
                num(&a3),
                num(&a2),
                num(&a1)
            ),
        }
    }

    fn label_toml(label: &Label) -> String {
        match *label {
            Label::Lr {
                centre,
                left,
                right,
                shape,
            } => format!(
                "{{ kind = \"lr\", centre = {}, left = {}, right = {}, shape = {} }}",
                num(&centre),
                num(&left),
                num(&right),
                shape_toml(shape)
            ),
            Label::Gaussian { centre, width } => {
                format!(
                    "{{ kind = \"gaussian\", centre = {}, width = {} }}",
                    num(&centre),
                    num(&width)
                )
            }
            Label::SigmoidFalling { centre, slope } => format!(
                "{{ kind = \"sigmoid_falling\", centre = {}, slope = {} }}",
                num(&centre),
                num(&slope)
            ),
            Label::SigmoidRising { centre, slope } => format!(
                "{{ kind = \"sigmoid_rising\", centre = {}, slope = {} }}",
                num(&centre),
                num(&slope)
            ),
        }
    }

    fn shape_rust(shape: Shape<f64>) -> String {
        match shape {
            Shape::TypeI { b } => format!("nfcore::Shape::TypeI {{ b: {} }}", num(&b)),
            Shape::TypeII { b } => format!("nfcore::Shape::TypeII {{ b: {} }}", num(&b)),
            Shape::TypeIII { b } => format!("nfcore::Shape::TypeIII {{ b: {} }}", num(&b)),
            Shape::TypeIV { a3, a2, a1 } => format!(
                "nfcore::Shape::TypeIV {{ a3: {}, a2: {}, a1: {} }}",
                num(&a3),
                num(&a2),
                num(&a1)
            ),
        }
    }

    fn label_rust(label: &Label) -> String {
        let path = "nfcore::design_file::Label";
        match *label {
            Label::Lr {
                centre,
                left,
                right,
                shape,
            } => format!(
                "{path}::Lr {{ centre: {}, left: {}, right: {}, shape: {} }}",
                num(&centre),
                num(&left),
                num(&right),
                shape_rust(shape)
            ),
            Label::Gaussian { centre, width } => {
                format!(
                    "{path}::Gaussian {{ centre: {}, width: {} }}",
                    num(&centre),
                    num(&width)
                )
            }
            Label::SigmoidFalling { centre, slope } => {
                format!(
                    "{path}::SigmoidFalling {{ centre: {}, slope: {} }}",
                    num(&centre),
                    num(&slope)
                )
            }
            Label::SigmoidRising { centre, slope } => {
                format!(
                    "{path}::SigmoidRising {{ centre: {}, slope: {} }}",
                    num(&centre),
                    num(&slope)
                )
            }
        }
    }
}

#[cfg(all(test, feature = "design-file"))]
mod tests {
    use super::*;
    use crate::Projection;
    use crate::riccati::{companion, input_vector, solve};
    use nalgebra::{Dyn, Matrix2, SMatrix, U2, Vector1, Vector2};

    /// A 9-rule design of one subsystem over (x, ẋ), with every kind of label and an awkward float.
    fn controller() -> Controller<f64, U1, U2, U2, Const<6>, Const<9>> {
        let shape = Shape::TypeIII { b: 2.0 };
        let position = [
            Membership::lr(-0.5, 0.1 + 0.2, 0.5, Shape::TypeI { b: 1.5 }).unwrap(),
            Membership::lr(0.0, 0.5, 0.25, shape).unwrap(),
            Membership::gaussian(0.5, 1e-3).unwrap(),
        ];
        let velocity = [
            Membership::sigmoid_falling(-1.0, 5.0).unwrap(),
            Membership::lr(
                0.0,
                1.0,
                1.0,
                Shape::TypeIV {
                    a3: 2.0,
                    a2: -3.0,
                    a1: 0.0,
                },
            )
            .unwrap(),
            Membership::sigmoid_rising(1.0, 5.0).unwrap(),
        ];
        let rule_base = GridRuleBase::new(&[0, 1], &[&position, &velocity]).unwrap();
        let alpha = Vector2::new(25.0, 10.0);
        let riccati = solve(
            &companion(&alpha).unwrap(),
            &input_vector(U2),
            &(Matrix2::identity() * 10.0),
            0.5,
        )
        .unwrap();
        let settings = Settings {
            bounds: Bounds {
                centres: 20.0,
                spreads: 5.0,
                credits: 2.0,
                boundary_layer: 0.05,
            },
            deadzone: 1e-300,
            supervisor: Supervisor::General {
                delta_diagonal: 0.1,
                delta_singular: 0.05,
            },
            projection: Projection::Radial,
            symmetric: false,
            adapt_spreads: true,
        };
        let gains = Gains {
            centres: Vector1::new(20.0),
            spreads: Vector1::new(1.0 / 3.0),
            credits: SMatrix::<f64, 1, 1>::new(0.5),
        };
        let design = Design::new(
            Vector1::new(rule_base),
            shape,
            alpha,
            Vector1::new(riccati.p),
            gains,
            settings,
        )
        .unwrap();
        let theta: [f64; 9] = core::array::from_fn(|j| (j as f64 - 4.0) / 7.0);
        let mut c = Controller::new(
            design,
            Parameters::from_slices(1, 9, &theta, &[0.0; 9], &[5e-324; 9]).unwrap(),
        )
        .unwrap();
        c.set_counters(Counters {
            steps: 7,
            adaptations: 5,
            deadzone: 2,
            supervisor_interventions: 1,
            projections: 3,
            ..Counters::default()
        });
        c
    }

    fn text() -> String {
        DesignFile::of_controller(&controller()).to_toml()
    }

    fn error_of(text: &str) -> FileError {
        DesignFile::parse(text).unwrap_err()
    }

    #[test]
    fn a_controller_round_trips_bit_for_bit() {
        let original = controller();
        let file = DesignFile::parse(&text()).unwrap();
        assert!(file.is_controller());
        assert_eq!((file.subsystems(), file.order(), file.rules()), (1, 2, 9));
        assert_eq!(
            (file.inputs(0), file.labels(0), file.inputs(1)),
            (Some(2), Some(6), None)
        );
        let read: Controller<f64, U1, U2, U2, Const<6>, Const<9>> = file.controller().unwrap();
        assert_eq!(read.design(), original.design());
        assert_eq!(read.parameters(), original.parameters());
        assert_eq!(read.counters(), original.counters());
        // Written again, the same text: every float in shortest round-trip form.
        assert_eq!(file.to_toml(), text());
        assert!(text().contains("left = 0.30000000000000004"), "{}", text());
        assert!(text().contains("deadzone = 1e-300"));
        assert!(text().contains("5e-324"));
    }

    #[test]
    fn runtime_sizes_step_as_the_fixed_ones() {
        let mut fixed = controller();
        let mut dynamic: DynController<f64> = DesignFile::parse(&text()).unwrap().controller().unwrap();
        let x = SMatrix::<f64, 2, 1>::new(0.1, -0.2);
        let target = crate::Reference {
            trajectory: SMatrix::<f64, 2, 1>::new(0.0, 0.1),
            feedforward: Vector1::new(0.0),
        };
        let xd = nalgebra::DMatrix::from_column_slice(2, 1, x.as_slice());
        let target_d = crate::Reference {
            trajectory: nalgebra::DMatrix::from_column_slice(2, 1, target.trajectory.as_slice()),
            feedforward: nalgebra::DVector::from_column_slice(target.feedforward.as_slice()),
        };
        for _ in 0..20 {
            let u = fixed.step(&x, &target, 1e-3).unwrap().u[0];
            let v = dynamic.step(&xd, &target_d, 1e-3).unwrap().u[0];
            assert_eq!(u.to_bits(), v.to_bits());
        }
        assert_eq!(
            fixed.parameters().theta_c.as_slice(),
            dynamic.parameters().theta_c.as_slice()
        );
    }

    #[test]
    fn a_fixed_size_other_than_the_files_is_refused() {
        let file = DesignFile::parse(&text()).unwrap();
        let wrong = file.design::<f64, U1, U2, U2, Const<6>, Const<8>>().unwrap_err();
        assert!(
            matches!(wrong, FileError::Invalid { ref key, error: Error::Dimension { expected: 8, found: 9, .. } } if key == "rule_base"),
            "{wrong}"
        );
        let wrong = file.design::<f64, U2, Dyn, Dyn, Dyn, Dyn>().unwrap_err();
        assert!(
            matches!(wrong, FileError::Invalid { ref key, .. } if key == "subsystems"),
            "{wrong}"
        );
    }

    #[test]
    fn a_design_file_has_no_controller() {
        let design = DesignFile::of_design(controller().design()).to_toml();
        let file = DesignFile::parse(&design).unwrap();
        assert!(!file.is_controller());
        assert_eq!(
            file.design::<f64, U1, U2, U2, Const<6>, Const<9>>().unwrap(),
            *controller().design()
        );
        assert_eq!(
            file.parameters::<f64, U1, Const<9>>().unwrap_err(),
            FileError::Missing("parameters")
        );
        assert!(file.to_rust("x").is_err());
    }

    #[test]
    fn unknown_and_missing_keys_are_named() {
        let unknown = error_of(&text().replace("symmetric = false", "symmetric = false\nsymetric = true"));
        assert!(
            matches!(unknown, FileError::Syntax(ref m) if m.contains("unknown field `symetric`")),
            "{unknown}"
        );
        let nested = error_of(&text().replace("boundary_layer = 0.05", "boundary_layer = 0.05\nlayer = 1.0"));
        assert!(
            matches!(nested, FileError::Syntax(ref m) if m.contains("`layer`")),
            "{nested}"
        );
        let label = error_of(&text().replace("width = 0.001", "width = 0.001, height = 1.0"));
        assert!(
            matches!(label, FileError::Syntax(ref m) if m.contains("`height`")),
            "{label}"
        );
        let missing = error_of(&text().replace("deadzone = 1e-300\n", ""));
        assert!(
            matches!(missing, FileError::Syntax(ref m) if m.contains("missing field `deadzone`")),
            "{missing}"
        );
        let kind = error_of(&text().replace("\"type_i\"", "\"type_v\""));
        assert!(
            matches!(kind, FileError::Syntax(ref m) if m.contains("type_v")),
            "{kind}"
        );
        let state = error_of(&text().replace("[state]", "[other]"));
        assert!(
            matches!(state, FileError::Syntax(ref m) if m.contains("`other`")),
            "{state}"
        );
    }

    #[test]
    fn format_and_version_are_checked_first() {
        let version = error_of(&text().replace("version = 1", "version = 2"));
        assert!(
            matches!(version, FileError::Format { key: "version", ref found, .. } if found == "2"),
            "{version}"
        );
        let format = error_of(&text().replace("\"neurofuzzy-design\"", "\"fis\""));
        assert!(matches!(format, FileError::Format { key: "format", .. }), "{format}");
        assert!(matches!(error_of("x = 1"), FileError::Format { key: "format", ref found, .. } if found == "missing"));
        assert!(matches!(error_of("x = "), FileError::Syntax(_)));
    }

    #[test]
    fn invalid_values_name_their_key() {
        let key = |text: String| match DesignFile::parse(&text) {
            Err(FileError::Invalid { key, .. }) | Err(FileError::Size { key, .. }) => key,
            other => panic!("{other:?}"),
        };
        assert_eq!(
            key(text().replace("width = 0.001", "width = 0.0")),
            "rule_base[0].labels[0][2]"
        );
        assert_eq!(
            key(text().replace("slope = 5.0 }", "slope = -5.0 }")),
            "rule_base[0].labels[1][0]"
        );
        assert_eq!(
            key(text().replace("credits = [[0.5]]", "credits = [[-0.5]]")),
            "gains.credits"
        );
        assert_eq!(
            key(text().replace("alpha = [[25.0, 10.0]]", "alpha = [[25.0]]")),
            "alpha[0]"
        );
        assert_eq!(
            key(text().replace("alpha = [[25.0, 10.0]]", "alpha = [[25.0, -10.0]]")),
            "alpha"
        );
        assert_eq!(
            key(text().replace("boundary_layer = 0.05", "boundary_layer = 0.0")),
            "bounds.boundary_layer"
        );
        assert_eq!(key(text().replace("deadzone = 1e-300", "deadzone = -1.0")), "deadzone");
        assert_eq!(
            key(text().replace("delta_singular = 0.05", "delta_singular = 0.5")),
            "supervisor.delta_singular"
        );
        assert_eq!(key(text().replacen("b = 2.0", "b = 0.0", 1)), "shape");
        assert_eq!(key(text().replace("inputs = [0, 1]", "inputs = [0, 2]")), "rule_base");
        assert_eq!(key(text().replace("a3 = 2.0", "a3 = 3.0")), "rule_base[0].labels[1][1]");
        // The box M widened by ε*, |θc| ≤ 20.05, binds either projection: every step of both ends inside it.
        let theta = text().replace("theta_c = [[-0.5714285714285714", "theta_c = [[-21.0");
        assert_eq!(key(theta.clone()), "parameters.theta_c");
        assert_eq!(
            key(theta.replace("\"radial\"", "\"componentwise\"")),
            "parameters.theta_c"
        );
        let riccati = error_of(&text().replacen("riccati = [[[", "riccati = [[[-", 1));
        assert!(
            matches!(riccati, FileError::Invalid { ref key, error: Error::Inconsistent(_) } if key == "riccati"),
            "{riccati}"
        );
    }

    #[test]
    fn rust_source_holds_the_sizes_and_every_value() {
        let rust = DesignFile::parse(&text()).unwrap().to_rust("tracker").unwrap();
        assert!(rust.contains("pub const TRACKER_RULES: usize = 9;"));
        assert!(rust.contains("pub static TRACKER: nfcore::design_file::ControllerData<1, 2, 2, 6, 9>"));
        assert!(rust.contains("left: 0.30000000000000004"));
        assert!(rust.contains("nfcore::Projection::Radial"));
    }

    #[test]
    fn fixed_data_builds_the_same_controller() {
        let original = controller();
        let file = DesignFile::of_controller(&original);
        // What a build script would write for this file, by hand.
        let labels = |i: usize| -> [Label; 6] {
            let rb = original.design().rule_base(i).unwrap();
            let all: [Membership<f64>; 6] = core::array::from_fn(|l| {
                if l < 3 {
                    rb.labels(0).unwrap()[l]
                } else {
                    rb.labels(1).unwrap()[l - 3]
                }
            });
            all.map(|m| Label::of(&m))
        };
        let p = original.design().riccati(0).unwrap();
        let omega: [f64; 9] = core::array::from_fn(|j| original.parameters().omega[(j, 0)]);
        let data = ControllerData::<1, 2, 2, 6, 9> {
            rule_bases: [RuleBaseData {
                inputs: [0, 1],
                counts: [3, 3],
                labels: labels(0),
            }],
            shape: Shape::TypeIII { b: 2.0 },
            alpha: [[25.0, 10.0]],
            riccati: [[[p[(0, 0)], p[(0, 1)]], [p[(1, 0)], p[(1, 1)]]]],
            gain_centres: [20.0],
            gain_spreads: [1.0 / 3.0],
            gain_credits: [[0.5]],
            settings: original.design().settings(),
            theta_c: [core::array::from_fn(|j| original.parameters().theta_c[(j, 0)])],
            theta_a: [[0.0; 9]],
            omega: [[omega]],
            frozen: false,
            counters: original.counters(),
        };
        let built = data.controller::<f64>().unwrap();
        assert_eq!(built.design(), original.design());
        assert_eq!(built.parameters(), original.parameters());
        assert_eq!(DesignFile::of_controller(&built), file);
        // In f32 the values are rounded once, as the f32 design built from the same numbers.
        let single = data.controller::<f32>().unwrap();
        assert_eq!(single.design().alpha()[(1, 0)], 10.0_f32);
        let mut bad = data;
        bad.rule_bases[0].counts = [2, 3];
        assert!(matches!(
            bad.design::<f64>(),
            Err(Error::Dimension {
                name: "labels (all inputs)",
                ..
            })
        ));
        bad.rule_bases[0].counts = [2, 4];
        assert!(matches!(
            bad.design::<f64>(),
            Err(Error::Dimension {
                name: "rules",
                expected: 9,
                found: 8
            })
        ));
    }
}
