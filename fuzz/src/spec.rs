//! A fuzzed design: sizes, labels, shape, α, the Riccati weights (or a given P), gains, bounds, deadzone,
//! supervisor and projection, built into an `nfcore::Design` the way a user would build one.

use arbitrary::{Arbitrary, Result as ArbResult, Unstructured};
use nalgebra::{DefaultAllocator, Dim, DimMin, DimMul, OMatrix, OVector, U1};
use nfcore::dims::ControllerAllocator;
use nfcore::{
    Bounds, Controller, Design, Gains, GridRuleBase, Membership, Parameters, Projection, Real, Settings, Shape,
    Supervisor, riccati,
};

use crate::num::{Num, cycle, cycle_pos};

/// The sizes of a design: `subsystems` (n), `order` (p) and the label count of each rule-base input.
#[derive(Clone, Debug, PartialEq)]
pub struct Sizes {
    /// n.
    pub subsystems: usize,
    /// p.
    pub order: usize,
    /// The label count of each input (their product is the rule count m).
    pub labels: Vec<usize>,
}

impl Sizes {
    /// Runtime sizes drawn within the given ceilings (each at least 1).
    pub fn arbitrary_within(
        u: &mut Unstructured<'_>,
        subsystems: usize,
        order: usize,
        inputs: usize,
        labels: usize,
    ) -> ArbResult<Self> {
        let n = u.int_in_range(1..=subsystems)?;
        let p = u.int_in_range(1..=order)?;
        let k = u.int_in_range(1..=inputs)?;
        let labels = (0..k).map(|_| u.int_in_range(1..=labels)).collect::<ArbResult<_>>()?;
        Ok(Self {
            subsystems: n,
            order: p,
            labels,
        })
    }

    /// The rule count m, if it fits in `usize`.
    pub fn rules(&self) -> Option<usize> {
        self.labels.iter().try_fold(1usize, |m, &l| m.checked_mul(l))
    }
}

/// The consequent or label shape of (14).
#[derive(Arbitrary, Clone, Copy, Debug, PartialEq)]
pub enum ShapeSpec {
    /// TYPE I with `b`.
    I(Num),
    /// TYPE II with `b`.
    II(Num),
    /// TYPE III with `b`.
    III(Num),
    /// TYPE IV with (a3, a2, a1).
    IV(Num, Num, Num),
}

impl ShapeSpec {
    /// The shape, unvalidated (the design validates it).
    pub fn build<T: Real>(self) -> Shape<T> {
        match self {
            ShapeSpec::I(b) => Shape::TypeI { b: T::lit(b.pos()) },
            ShapeSpec::II(b) => Shape::TypeII { b: T::lit(b.pos()) },
            ShapeSpec::III(b) => Shape::TypeIII { b: T::lit(b.pos()) },
            ShapeSpec::IV(a3, a2, a1) => Shape::TypeIV {
                a3: T::lit(a3.get()),
                a2: T::lit(a2.get()),
                a1: T::lit(a1.get()),
            },
        }
    }
}

/// One label of an input.
#[derive(Arbitrary, Clone, Copy, Debug, PartialEq)]
pub enum LabelSpec {
    /// An LR set (centre, left spread, right spread, shape).
    Lr(Num, Num, Num, ShapeSpec),
    /// A Gaussian (centre, width), built from the enum's fields, unvalidated.
    Gaussian(Num, Num),
    /// A falling sigmoid (centre, slope), unvalidated.
    Falling(Num, Num),
    /// A rising sigmoid (centre, slope), unvalidated.
    Rising(Num, Num),
}

impl LabelSpec {
    /// The membership function with its centre moved by `shift`; `None` where the LR constructor refuses it
    /// (the rule base's own validation sees the other kinds).
    pub fn build<T: Real>(self, shift: f64) -> Option<Membership<T>> {
        let c = |centre: Num| T::lit(centre.get() + shift);
        match self {
            LabelSpec::Lr(centre, left, right, shape) => {
                Membership::lr(c(centre), T::lit(left.pos()), T::lit(right.pos()), shape.build()).ok()
            }
            LabelSpec::Gaussian(centre, width) => Some(Membership::Gaussian {
                centre: c(centre),
                width: T::lit(width.pos()),
            }),
            LabelSpec::Falling(centre, slope) => Some(Membership::SigmoidFalling {
                centre: c(centre),
                slope: T::lit(slope.pos()),
            }),
            LabelSpec::Rising(centre, slope) => Some(Membership::SigmoidRising {
                centre: c(centre),
                slope: T::lit(slope.pos()),
            }),
        }
    }
}

/// α of (24), the same for every subsystem or per subsystem.
#[derive(Arbitrary, Clone, Debug, PartialEq)]
pub enum AlphaSpec {
    /// From poles `−|λ_k|` (Hurwitz whenever the values are moderate).
    Poles(Vec<Num>),
    /// Raw coefficients, column by column (α_1 first), cycling.
    Raw(Vec<Num>),
}

impl AlphaSpec {
    /// α as an `order × subsystems` column-major array.
    pub fn values(&self, order: usize, subsystems: usize) -> Vec<f64> {
        match self {
            AlphaSpec::Poles(poles) => {
                // (s + λ_1)…(s + λ_p): coefficient k is that of s^k; α_{k+1} = coefficient k for k < p.
                let mut poly = vec![1.0];
                for k in 0..order {
                    let lambda = cycle_pos(poles, k, 1.0);
                    let mut next = vec![0.0; poly.len() + 1];
                    for (j, &c) in poly.iter().enumerate() {
                        next[j] += lambda * c;
                        next[j + 1] += c;
                    }
                    poly = next;
                }
                (0..subsystems).flat_map(|_| poly[..order].to_vec()).collect()
            }
            AlphaSpec::Raw(values) => (0..order * subsystems).map(|k| cycle(values, k)).collect(),
        }
    }
}

/// Where each `P_i` comes from.
#[derive(Arbitrary, Clone, Debug, PartialEq)]
pub enum RiccatiSpec {
    /// Solve (35) with `Q = q I` and ρ.
    Solve(Num, Num),
    /// Solve (35) with a raw `Q` (row-major, cycling) and ρ.
    SolveMatrix(Vec<Num>, Num),
    /// A given diagonal `P` (positive definite for moderate values, whatever α is).
    GivenDiagonal(Vec<Num>),
    /// A given raw `P` (column-major, cycling).
    Given(Vec<Num>),
}

/// The supervisor of Ĝ.
#[derive(Arbitrary, Clone, Copy, Debug, PartialEq)]
pub enum SupervisorSpec {
    /// Symmetric positive definite, δ.
    Spd(Num),
    /// General, (δ_D, δ_G).
    General(Num, Num),
}

/// The initial parameters.
#[derive(Arbitrary, Clone, Debug, PartialEq)]
pub enum InitialSpec {
    /// All zero.
    Zeros,
    /// θc, θa, ω filled from the values, cycling.
    Values(Vec<Num>),
}

/// A whole design, its initial parameters, and the plant a closed-loop run drives.
#[derive(Arbitrary, Clone, Debug, PartialEq)]
pub struct DesignSpec {
    /// Label pool: input k's label j is entry `(7k + j) mod len`.
    pub labels: Vec<LabelSpec>,
    /// The state index each input reads (`mod n·p` unless `wild_inputs`).
    pub inputs: Vec<u8>,
    /// Read the state indices as given, possibly beyond the state.
    pub wild_inputs: bool,
    /// Give subsystem i its own rule base, the labels shifted by `i · shift` (0 keeps it shared).
    pub shift: Num,
    /// The consequent shape.
    pub shape: ShapeSpec,
    /// α.
    pub alpha: AlphaSpec,
    /// P.
    pub riccati: RiccatiSpec,
    /// Gains on θc, θa, ω (cycling).
    pub gains: Vec<Num>,
    /// Make the credit gains symmetric (needed by the symmetric variant).
    pub symmetric_gains: bool,
    /// Bounds on θc, θa, ω and ε*.
    pub bounds: [Num; 4],
    /// d_0.
    pub deadzone: Num,
    /// The supervisor.
    pub supervisor: SupervisorSpec,
    /// Radial rather than component-wise projection.
    pub radial: bool,
    /// The symmetric variant (39).
    pub symmetric: bool,
    /// Adapt θa.
    pub adapt_spreads: bool,
    /// The initial parameters.
    pub initial: InitialSpec,
}

/// The design and initial parameters of `spec` at `sizes`, or `None` where a constructor refused them (the
/// refusal itself is the expected outcome: a constructor has no state to keep).
#[allow(clippy::type_complexity)]
pub fn build<T, N, P, K, L, M>(
    spec: &DesignSpec,
    sizes: &Sizes,
) -> Option<(Design<T, N, P, K, L, M>, Parameters<T, N, M>)>
where
    T: Real,
    N: DimMul<N>,
    P: DimMin<P, Output = P>,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    let (n, p) = (sizes.subsystems, sizes.order);
    let state = n * p;
    let inputs: Vec<usize> = (0..sizes.labels.len())
        .map(|k| {
            let raw = spec.inputs.get(k).copied().map_or(k, usize::from);
            if spec.wild_inputs { raw } else { raw % state }
        })
        .collect();
    let shift = if spec.shift.get().is_finite() {
        spec.shift.get()
    } else {
        0.0
    };
    let mut rule_bases = Vec::with_capacity(n);
    for i in 0..n {
        let offset = shift * i as f64;
        let mut sets: Vec<Vec<Membership<T>>> = Vec::with_capacity(sizes.labels.len());
        for (k, &count) in sizes.labels.iter().enumerate() {
            let mut set = Vec::with_capacity(count);
            for j in 0..count {
                let label = if spec.labels.is_empty() {
                    LabelSpec::Gaussian(Num::of(j as f64 - 1.0), Num::of(1.0))
                } else {
                    spec.labels[(7 * k + j) % spec.labels.len()]
                };
                set.push(label.build(offset)?);
            }
            sets.push(set);
        }
        let slices: Vec<&[Membership<T>]> = sets.iter().map(Vec::as_slice).collect();
        rule_bases.push(GridRuleBase::<T, K, L, M>::new(&inputs, &slices).ok()?);
    }
    let dn = N::from_usize(n);
    let dp = P::from_usize(p);
    let rule_bases = OVector::from_iterator_generic(dn, U1, rule_bases);
    let alpha_values = spec.alpha.values(p, n);
    let alpha = OMatrix::<T, P, N>::from_fn_generic(dp, dn, |k, i| T::lit(alpha_values[i * p + k]));
    let riccati = match &spec.riccati {
        RiccatiSpec::Solve(q, rho) => {
            let q = OMatrix::<T, P, P>::identity_generic(dp, dp) * T::lit(q.pos());
            riccati::subsystem_solutions(&alpha, &q, T::lit(rho.pos())).ok()?
        }
        RiccatiSpec::SolveMatrix(q, rho) => {
            let q = OMatrix::<T, P, P>::from_fn_generic(dp, dp, |r, c| T::lit(cycle(q, r * p + c)));
            riccati::subsystem_solutions(&alpha, &q, T::lit(rho.pos())).ok()?
        }
        RiccatiSpec::GivenDiagonal(d) => OVector::from_fn_generic(dn, U1, |i, _| {
            OMatrix::<T, P, P>::from_fn_generic(dp, dp, |r, c| {
                if r == c {
                    T::lit(cycle_pos(d, i * p + r, 1.0))
                } else {
                    T::zero()
                }
            })
        }),
        RiccatiSpec::Given(v) => OVector::from_fn_generic(dn, U1, |i, _| {
            OMatrix::<T, P, P>::from_fn_generic(dp, dp, |r, c| T::lit(cycle(v, i * p * p + c * p + r)))
        }),
    };
    let g = |k: usize| T::lit(cycle_pos(&spec.gains, k, 1.0));
    let gains = Gains {
        centres: OVector::from_fn_generic(dn, U1, |i, _| g(i)),
        spreads: OVector::from_fn_generic(dn, U1, |i, _| g(n + i)),
        credits: OMatrix::from_fn_generic(dn, dn, |i, j| {
            let (i, j) = if spec.symmetric_gains {
                (i.min(j), i.max(j))
            } else {
                (i, j)
            };
            g(2 * n + i * n + j)
        }),
    };
    let [c, s, w, e] = spec.bounds;
    let settings = Settings {
        bounds: Bounds {
            centres: T::lit(c.pos()),
            spreads: T::lit(s.pos()),
            credits: T::lit(w.pos()),
            boundary_layer: T::lit(e.pos()),
        },
        deadzone: T::lit(spec.deadzone.pos()),
        supervisor: match spec.supervisor {
            SupervisorSpec::Spd(delta) => Supervisor::SymmetricPositiveDefinite {
                delta: T::lit(delta.pos()),
            },
            SupervisorSpec::General(d, s) => Supervisor::General {
                delta_diagonal: T::lit(d.pos()),
                delta_singular: T::lit(s.pos()),
            },
        },
        projection: if spec.radial {
            Projection::Radial
        } else {
            Projection::Componentwise
        },
        symmetric: spec.symmetric,
        adapt_spreads: spec.adapt_spreads,
    };
    let design = Design::new(rule_bases, spec.shape.build(), alpha, riccati, gains, settings).ok()?;
    let m = design.rules();
    let parameters = match &spec.initial {
        InitialSpec::Zeros => Parameters::zeros(dn, M::from_usize(m)),
        InitialSpec::Values(v) => {
            let values = |offset: usize, len: usize| (0..len).map(|k| T::lit(cycle(v, offset + k))).collect::<Vec<T>>();
            let (a, b) = (m * n, m * n * n);
            Parameters::from_slices(n, m, &values(0, a), &values(a, a), &values(2 * a, b)).ok()?
        }
    };
    Some((design, parameters))
}

/// The controller of `design`, starting from `parameters` or, where those are refused, from zeros.
///
/// # Panics
/// When the zero parameters are refused: they lie in every box, so that is a finding.
pub fn controller<T, N, P, K, L, M>(
    design: Design<T, N, P, K, L, M>,
    parameters: Parameters<T, N, M>,
) -> Controller<T, N, P, K, L, M>
where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    let n = N::from_usize(design.subsystems());
    let m = M::from_usize(design.rules());
    match Controller::new(design.clone(), parameters) {
        Ok(c) => c,
        Err(_) => match Controller::new(design, Parameters::zeros(n, m)) {
            Ok(c) => c,
            Err(e) => panic!("zero parameters refused by a valid design: {e}"),
        },
    }
}
