//! A [`Design`] (and a [`Controller`]) by named arguments, with the defaults of [`crate::defaults`], the same
//! as the Python binding's.
//!
//! Required, as in Python (no value is a safe guess for an unknown plant): the rule base, α, the gains
//! `gain_centres`, `gain_spreads`, `gain_credits`, the bounds `bound_centres`, `bound_spreads`, `bound_credits`
//! and the `deadzone`. Everything else has a default:
//!
//! | argument | default |
//! |---|---|
//! | `riccati` | solved from α, `q` and `rho` by (35) ([`crate::riccati::solve`]), per subsystem |
//! | `q` (or `q_matrix`, `q_each`) | `Q = Q_SCALE · I`, [`defaults::Q_SCALE`] = 10 |
//! | `rho` | [`defaults::RHO`] = 0.5 |
//! | `shape` | TYPE III with `b =` [`defaults::SHAPE_EXPONENT`] = 2 |
//! | `boundary_layer` | ε* = [`defaults::BOUNDARY_LAYER`] = 0.05 |
//! | `supervisor` | symmetric positive definite with δ = [`defaults::DELTA`] = 0.1 |
//! | `projection` | [`Projection::Componentwise`] |
//! | `symmetric` | `false` |
//! | `adapt_spreads` | [`defaults::ADAPT_SPREADS`] = `false` |
//! | initial parameters ([`Parameters::initial`]) | θc = θa = 0, ω_ii = [`defaults::INITIAL_CREDIT`] = 0, ω_ij = 0 |
//!
//! One subsystem needs no wrapper: the rule base goes in as it is (shared by every subsystem) and α as a plain
//! vector. The controller of the README, 25 rules on the plant `ÿ = −3 sin y − 0.5 ẏ + (1.5 + 0.5 cos y) u`:
//!
//! ```
//! use nfcore::nalgebra::{Matrix2, Vector2};
//! use nfcore::{Design, GridRuleBase, Membership, Shape};
//!
//! type ReadmeController = nfcore::controller_type!(f64, subsystems = 1, order = 2, labels = [5, 5]);
//!
//! let labels: [Membership<f64>; 5] = Membership::evenly_spaced(-0.8, 0.8, Shape::TypeIII { b: 2.0 })?;
//! let controller: ReadmeController = Design::builder(
//!     GridRuleBase::new(&[0, 1], &[&labels, &labels])?, // 25 rules over (y, ẏ)
//!     Vector2::new(4.0, 4.0),                           // error poles of s² + 4 s + 4
//! )
//! .q(1.0)
//! .rho(0.5)
//! .gain_centres(20.0)
//! .gain_spreads(5.0)
//! .gain_credits(0.5)
//! .bound_centres(15.0)
//! .bound_spreads(6.0)
//! .bound_credits(2.0)
//! .deadzone(0.001)
//! .controller()?;
//! let design = controller.design();
//! assert_eq!((design.subsystems(), design.order(), design.rules()), (1, 2, 25));
//! // P solves (35), Aᵀ P + P A + ρ⁻² P b bᵀ P + Q = 0, for A = [0 1; −4 −4], b = (0, 1), Q = I, ρ = 0.5.
//! let p = design.riccati(0).expect("subsystem 0");
//! let a = Matrix2::new(0.0, 1.0, -4.0, -4.0);
//! let pb = p * Vector2::new(0.0, 1.0);
//! let residual = a.transpose() * p + p * a + pb * pb.transpose() / 0.25 + Matrix2::identity();
//! assert!(residual.amax() < 1e-9, "{residual}");
//! assert_eq!(controller.parameters().credits(0, 0), Some(&[0.0; 25][..])); // ω_ii = 0: Ĝ = I at the start
//! # Ok::<(), nfcore::Error>(())
//! ```
//!
//! The default `Q = 10 I` is infeasible at ρ = 0.5 for these slow error poles: the error names the smallest
//! feasible ρ, here γ* = `sqrt(5/6)` (the peak of `|Q^½ (jω − A)⁻¹ b|`, at ω² = 2).
//!
//! ```
//! # use nfcore::nalgebra::Vector2;
//! # use nfcore::{Design, Error, GridRuleBase, Membership, Shape};
//! # let labels: [Membership<f64>; 5] = Membership::evenly_spaced(-0.8, 0.8, Shape::TypeIII { b: 2.0 })?;
//! # let rule_base: nfcore::rule_base_type!(f64, labels = [5, 5]) = GridRuleBase::new(&[0, 1], &[&labels, &labels])?;
//! let builder = Design::builder(rule_base, Vector2::new(4.0, 4.0))
//!     .gain_centres(20.0).gain_spreads(5.0).gain_credits(0.5)
//!     .bound_centres(15.0).bound_spreads(6.0).bound_credits(2.0);
//! assert_eq!(builder.clone().build().err(), Some(Error::Missing("deadzone")));
//! let Some(Error::Infeasible { rho, gamma_star }) = builder.deadzone(0.001).build().err() else {
//!     panic!("Q = 10 I, rho = 0.5 is infeasible here");
//! };
//! assert_eq!(rho, 0.5);
//! assert!((gamma_star - (5.0_f64 / 6.0).sqrt()).abs() < 1e-9);
//! # Ok::<(), nfcore::Error>(())
//! ```
//!
//! A missing required argument is [`Error::Missing`] naming it; every other error is the one [`Design::new`]
//! or the Riccati design gives, naming its argument, e.g. [`Error::Infeasible`] with the smallest feasible ρ.

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, DimMin, DimMul, OMatrix, OVector, U1};

use crate::adaptation::{Bounds, Projection};
use crate::controller::Controller;
use crate::defaults;
use crate::design::{Design, Gains, Settings};
use crate::dims::ControllerAllocator;
use crate::error::{Error, Result, same_size};
use crate::membership::Shape;
use crate::parameters::Parameters;
use crate::real::Real;
use crate::riccati;
use crate::rule_base::GridRuleBase;
use crate::supervisor::Supervisor;

/// The gains of the builder: one value for every subsystem, or one per subsystem.
#[derive(Clone, Debug)]
enum GainsGiven<T, N>
where
    T: Real,
    N: Dim,
    DefaultAllocator: Allocator<N> + Allocator<N, N>,
{
    Scalars {
        centres: Option<T>,
        spreads: Option<T>,
        credits: Option<T>,
    },
    Each(Gains<T, N>),
}

/// Named arguments for a [`Design`]: see the [module documentation](self) for what is required and the
/// defaults. Made by [`Design::builder`].
#[derive(Clone, Debug)]
#[must_use = "a builder does nothing until `.build()` or `.controller()`"]
pub struct DesignBuilder<T, N, P, K, L, M>
where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    rule_bases: OVector<GridRuleBase<T, K, L, M>, N>,
    alpha: OMatrix<T, P, N>,
    /// `Q_i` of each subsystem.
    q: OVector<OMatrix<T, P, P>, N>,
    rho: T,
    riccati: Option<OVector<OMatrix<T, P, P>, N>>,
    shape: Shape<T>,
    gains: GainsGiven<T, N>,
    bound_centres: Option<T>,
    bound_spreads: Option<T>,
    bound_credits: Option<T>,
    boundary_layer: T,
    deadzone: Option<T>,
    supervisor: Supervisor<T>,
    projection: Projection,
    symmetric: bool,
    adapt_spreads: bool,
}

impl<T, N, P, K, L, M> Design<T, N, P, K, L, M>
where
    T: Real,
    N: DimMul<N>,
    P: DimMin<P, Output = P>,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    /// A builder for a design whose every subsystem uses `rule_base`, with α of (24) in `alpha` (column `i` is
    /// α_i, `α_i1` multiplying the position error; for one subsystem a plain vector). The number of
    /// subsystems is `alpha`'s column count; [`DesignBuilder::rule_bases`] gives each its own rule base.
    pub fn builder(rule_base: GridRuleBase<T, K, L, M>, alpha: OMatrix<T, P, N>) -> DesignBuilder<T, N, P, K, L, M> {
        let (p, n) = alpha.shape_generic();
        DesignBuilder {
            rule_bases: OVector::from_element_generic(n, U1, rule_base),
            q: OVector::from_element_generic(n, U1, OMatrix::identity_generic(p, p) * T::lit(defaults::Q_SCALE)),
            alpha,
            rho: T::lit(defaults::RHO),
            riccati: None,
            shape: Shape::TypeIII {
                b: T::lit(defaults::SHAPE_EXPONENT),
            },
            gains: GainsGiven::Scalars {
                centres: None,
                spreads: None,
                credits: None,
            },
            bound_centres: None,
            bound_spreads: None,
            bound_credits: None,
            boundary_layer: T::lit(defaults::BOUNDARY_LAYER),
            deadzone: None,
            supervisor: Supervisor::SymmetricPositiveDefinite {
                delta: T::lit(defaults::DELTA),
            },
            projection: Projection::Componentwise,
            symmetric: false,
            adapt_spreads: defaults::ADAPT_SPREADS,
        }
    }
}

impl<T, N, P, K, L, M> DesignBuilder<T, N, P, K, L, M>
where
    T: Real,
    N: DimMul<N>,
    P: DimMin<P, Output = P>,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    /// One rule base per subsystem instead of the shared one (all with the same rule count).
    pub fn rule_bases(mut self, rule_bases: OVector<GridRuleBase<T, K, L, M>, N>) -> Self {
        self.rule_bases = rule_bases;
        self
    }

    /// The Riccati weight `Q_i = q I` of (35) for every subsystem (default [`defaults::Q_SCALE`] `= 10`).
    /// Unused when [`Self::riccati`] is given.
    pub fn q(self, q: T) -> Self {
        let p = self.alpha.shape_generic().0;
        self.q_matrix(OMatrix::identity_generic(p, p) * q)
    }

    /// A full Riccati weight `Q` of (35), the same for every subsystem.
    pub fn q_matrix(mut self, q: OMatrix<T, P, P>) -> Self {
        self.q.fill(q);
        self
    }

    /// The Riccati weight `Q_i` of (35) of each subsystem.
    pub fn q_each(mut self, q: OVector<OMatrix<T, P, P>, N>) -> Self {
        self.q = q;
        self
    }

    /// The attenuation level ρ of (35) (default [`defaults::RHO`] `= 0.5`); it must exceed γ* of every
    /// subsystem. Unused when [`Self::riccati`] is given.
    pub fn rho(mut self, rho: T) -> Self {
        self.rho = rho;
        self
    }

    /// Explicit `P_i` of (35), one per subsystem, instead of solving them from α, `Q` and ρ.
    pub fn riccati(mut self, riccati: OVector<OMatrix<T, P, P>, N>) -> Self {
        self.riccati = Some(riccati);
        self
    }

    /// The consequent shape (default TYPE III, `b = 2`).
    pub fn shape(mut self, shape: Shape<T>) -> Self {
        self.shape = shape;
        self
    }

    /// The adaptation gain `(R_i^(c))⁻¹` of θc, the same for every subsystem (required).
    pub fn gain_centres(mut self, gain: T) -> Self {
        self.scalar_gains(|centres, _, _| *centres = Some(gain));
        self
    }

    /// The adaptation gain `(R_i^(a))⁻¹` of θa, the same for every subsystem (required).
    pub fn gain_spreads(mut self, gain: T) -> Self {
        self.scalar_gains(|_, spreads, _| *spreads = Some(gain));
        self
    }

    /// The adaptation gain `(R_i^(j))⁻¹` of every credit ω_ij (required).
    pub fn gain_credits(mut self, gain: T) -> Self {
        self.scalar_gains(|_, _, credits| *credits = Some(gain));
        self
    }

    /// Every gain per subsystem, instead of [`Self::gain_centres`], [`Self::gain_spreads`] and
    /// [`Self::gain_credits`].
    pub fn gains(mut self, gains: Gains<T, N>) -> Self {
        self.gains = GainsGiven::Each(gains);
        self
    }

    /// The bound `M` of (36) on every `|θc|` component (required).
    pub fn bound_centres(mut self, bound: T) -> Self {
        self.bound_centres = Some(bound);
        self
    }

    /// The bound on every `|θa|` component (required).
    pub fn bound_spreads(mut self, bound: T) -> Self {
        self.bound_spreads = Some(bound);
        self
    }

    /// The bound on every `|ω|` component (required).
    pub fn bound_credits(mut self, bound: T) -> Self {
        self.bound_credits = Some(bound);
        self
    }

    /// The boundary layer ε* of (37) (default [`defaults::BOUNDARY_LAYER`] `= 0.05`).
    pub fn boundary_layer(mut self, boundary_layer: T) -> Self {
        self.boundary_layer = boundary_layer;
        self
    }

    /// The deadzone size `d_0 ≥ 0` of (36) (required).
    pub fn deadzone(mut self, deadzone: T) -> Self {
        self.deadzone = Some(deadzone);
        self
    }

    /// The nonsingularity supervisor (default symmetric positive definite, δ = [`defaults::DELTA`] `= 0.1`).
    pub fn supervisor(mut self, supervisor: Supervisor<T>) -> Self {
        self.supervisor = supervisor;
        self
    }

    /// The projection onto the box M (default component-wise).
    pub fn projection(mut self, projection: Projection) -> Self {
        self.projection = projection;
        self
    }

    /// The symmetric-G variant (39) (default `false`).
    pub fn symmetric(mut self, symmetric: bool) -> Self {
        self.symmetric = symmetric;
        self
    }

    /// Whether θa adapts (default [`defaults::ADAPT_SPREADS`] `= false`).
    pub fn adapt_spreads(mut self, adapt_spreads: bool) -> Self {
        self.adapt_spreads = adapt_spreads;
        self
    }

    /// The validated design.
    ///
    /// # Errors
    /// [`Error::Missing`] naming the first required argument not given; the errors of the Riccati design
    /// ([`Error::Infeasible`] with γ*, [`Error::NotHurwitzRoot`] for an α whose error dynamics are unstable) and
    /// of [`Design::new`].
    pub fn build(self) -> Result<Design<T, N, P, K, L, M>> {
        let gains = match self.gains {
            GainsGiven::Each(gains) => gains,
            GainsGiven::Scalars {
                centres,
                spreads,
                credits,
            } => {
                let n = self.alpha.shape_generic().1;
                Gains {
                    centres: OVector::from_element_generic(n, U1, centres.ok_or(Error::Missing("gain_centres"))?),
                    spreads: OVector::from_element_generic(n, U1, spreads.ok_or(Error::Missing("gain_spreads"))?),
                    credits: OMatrix::from_element_generic(n, n, credits.ok_or(Error::Missing("gain_credits"))?),
                }
            }
        };
        let bounds = Bounds {
            centres: self.bound_centres.ok_or(Error::Missing("bound_centres"))?,
            spreads: self.bound_spreads.ok_or(Error::Missing("bound_spreads"))?,
            credits: self.bound_credits.ok_or(Error::Missing("bound_credits"))?,
            boundary_layer: self.boundary_layer,
        };
        let deadzone = self.deadzone.ok_or(Error::Missing("deadzone"))?;
        let riccati = match self.riccati {
            Some(given) => given,
            None => {
                same_size("q (one Q_i per subsystem)", self.alpha.ncols(), self.q.len())?;
                // P_i from A_i, the companion matrix of α_i, and Q_i (35).
                let mut solutions = self.q.clone();
                let b = riccati::input_vector(self.alpha.shape_generic().0);
                for (i, ((p, q), alpha)) in solutions
                    .iter_mut()
                    .zip(self.q.iter())
                    .zip(self.alpha.column_iter())
                    .enumerate()
                {
                    // Stable error dynamics first, so that an unstable α is reported as `alpha` with its root.
                    let alpha = alpha.into_owned();
                    crate::hurwitz::check_hurwitz(&alpha, i)?;
                    *p = riccati::solve(&riccati::companion(&alpha)?, &b, q, self.rho)?.p;
                }
                solutions
            }
        };
        let settings = Settings {
            bounds,
            deadzone,
            supervisor: self.supervisor,
            projection: self.projection,
            symmetric: self.symmetric,
            adapt_spreads: self.adapt_spreads,
        };
        Design::new(self.rule_bases, self.shape, self.alpha, riccati, gains, settings)
    }

    /// A controller of the validated design, starting from [`Parameters::initial`].
    ///
    /// # Errors
    /// As [`Self::build`].
    pub fn controller(self) -> Result<Controller<T, N, P, K, L, M>> {
        let design = self.build()?;
        let parameters = Parameters::initial(&design);
        Controller::new(design, parameters)
    }

    fn scalar_gains(&mut self, set: impl FnOnce(&mut Option<T>, &mut Option<T>, &mut Option<T>)) {
        if let GainsGiven::Each(_) = self.gains {
            self.gains = GainsGiven::Scalars {
                centres: None,
                spreads: None,
                credits: None,
            };
        }
        if let GainsGiven::Scalars {
            centres,
            spreads,
            credits,
        } = &mut self.gains
        {
            set(centres, spreads, credits);
        }
    }
}

impl<T, N, M> Parameters<T, N, M>
where
    T: Real,
    N: DimMul<N>,
    M: Dim,
    DefaultAllocator: Allocator<M, N> + Allocator<M, nalgebra::DimProd<N, N>>,
{
    /// The default initial parameters of `design`: θc = θa = 0, ω_ii = [`defaults::INITIAL_CREDIT`] (0, so
    /// Ĝ = I at the start) and ω_ij = 0 off the diagonal; the Python binding's `Parameters.initial`.
    pub fn initial<P, K, L>(design: &Design<T, N, P, K, L, M>) -> Self
    where
        P: Dim,
        K: Dim,
        L: Dim,
        DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
    {
        let n = N::from_usize(design.subsystems());
        let mut parameters = Self::zeros(n, M::from_usize(design.rules()));
        let credit = T::lit(defaults::INITIAL_CREDIT);
        for i in 0..design.subsystems() {
            if let Some(diagonal) = parameters.credits_mut(i, i) {
                diagonal.fill(credit);
            }
        }
        parameters
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{DMatrix, DVector, Dyn, Matrix2, U2, Vector2};

    use super::*;
    use crate::Reference;
    use crate::membership::Membership;

    type Fixed = crate::controller_type!(f64, subsystems = 2, order = 2, labels = [3, 2]);
    type Grid = crate::rule_base_type!(f64, labels = [3, 2]);

    fn labels() -> ([Membership<f64>; 3], [Membership<f64>; 2]) {
        let shape = Shape::TypeI { b: 1.0 };
        (
            Membership::evenly_spaced(-1.0, 1.0, shape).unwrap(),
            Membership::evenly_spaced(-2.0, 2.0, shape).unwrap(),
        )
    }

    /// The required arguments only, on a fixed-size rule base reading (y_1, ẏ_2).
    fn required<N, P, K, L, M>(
        rule_base: GridRuleBase<f64, K, L, M>,
        alpha: OMatrix<f64, P, N>,
    ) -> DesignBuilder<f64, N, P, K, L, M>
    where
        N: DimMul<N>,
        P: DimMin<P, Output = P>,
        K: Dim,
        L: Dim,
        M: Dim,
        DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
    {
        Design::builder(rule_base, alpha)
            .q(1.0)
            .gain_centres(20.0)
            .gain_spreads(5.0)
            .gain_credits(0.5)
            .bound_centres(15.0)
            .bound_spreads(6.0)
            .bound_credits(2.0)
            .deadzone(0.001)
    }

    fn alpha() -> Matrix2<f64> {
        Matrix2::new(4.0, 9.0, 4.0, 6.0) // columns (4, 4) and (9, 6)
    }

    #[test]
    fn unset_arguments_take_the_defaults_module() {
        let (a, b) = labels();
        let rule_base: Grid = GridRuleBase::new(&[0, 3], &[&a, &b]).unwrap();
        let design = required(rule_base.clone(), alpha()).rho(0.9).build().unwrap();
        let settings = design.settings();
        assert_eq!(settings.bounds.boundary_layer, defaults::BOUNDARY_LAYER);
        assert_eq!(
            settings.supervisor,
            Supervisor::SymmetricPositiveDefinite { delta: defaults::DELTA }
        );
        assert_eq!(settings.adapt_spreads, defaults::ADAPT_SPREADS);
        assert_eq!(settings.projection, Projection::Componentwise);
        assert!(!settings.symmetric);
        assert_eq!(
            design.shape(),
            Shape::TypeIII {
                b: defaults::SHAPE_EXPONENT
            }
        );
        // The Riccati design is (35) with Q = q I and the given ρ, solved per subsystem from its α.
        let q = Matrix2::identity();
        for i in 0..2 {
            let a = riccati::companion(&alpha().column(i).into_owned()).unwrap();
            let solved = riccati::solve(&a, &riccati::input_vector(U2), &q, 0.9).unwrap().p;
            assert_eq!(design.riccati(i), Some(&solved));
        }
        // Without q: Q = Q_SCALE I, without rho: RHO.
        let single: Grid = GridRuleBase::new(&[0, 1], &[&a, &b]).unwrap();
        let default_q = Design::builder(single, Vector2::new(10.0, 100.0))
            .gain_centres(1.0)
            .gain_spreads(1.0)
            .gain_credits(1.0)
            .bound_centres(1.0)
            .bound_spreads(1.0)
            .bound_credits(1.0)
            .deadzone(0.0)
            .build()
            .unwrap();
        let a = riccati::companion(&Vector2::new(10.0, 100.0)).unwrap();
        let q = Matrix2::identity() * defaults::Q_SCALE;
        let solved = riccati::solve(&a, &riccati::input_vector(U2), &q, defaults::RHO)
            .unwrap()
            .p;
        assert_eq!(default_q.riccati(0), Some(&solved));
    }

    #[test]
    fn the_documented_defaults_are_the_defaults_module() {
        let doc = include_str!("builder.rs");
        let quoted = [
            ("Q_SCALE", defaults::Q_SCALE),
            ("RHO", defaults::RHO),
            ("SHAPE_EXPONENT", defaults::SHAPE_EXPONENT),
            ("BOUNDARY_LAYER", defaults::BOUNDARY_LAYER),
            ("DELTA", defaults::DELTA),
            ("INITIAL_CREDIT", defaults::INITIAL_CREDIT),
        ];
        for (name, value) in quoted {
            let text = format!("[`defaults::{name}`] = {value}");
            assert!(doc.contains(&text), "the module documentation must say {text}");
        }
        let text = format!("[`defaults::ADAPT_SPREADS`] = `{}`", defaults::ADAPT_SPREADS);
        assert!(doc.contains(&text), "the module documentation must say {text}");
    }

    #[test]
    fn initial_parameters_start_every_credit_at_the_default() {
        let (a, b) = labels();
        let rule_base: Grid = GridRuleBase::new(&[0, 3], &[&a, &b]).unwrap();
        let controller: Fixed = required(rule_base, alpha()).rho(0.9).controller().unwrap();
        let parameters = controller.parameters();
        assert!(
            parameters
                .theta_c
                .iter()
                .chain(parameters.theta_a.iter())
                .all(|&v| v == 0.0)
        );
        for i in 0..2 {
            for j in 0..2 {
                let expected = if i == j { defaults::INITIAL_CREDIT } else { 0.0 };
                assert!(parameters.credits(i, j).unwrap().iter().all(|&w| w == expected));
            }
        }
    }

    #[test]
    fn each_missing_argument_is_named() {
        let (a, b) = labels();
        let rule_base = Grid::new(&[0, 3], &[&a, &b]).unwrap();
        let full = required(rule_base.clone(), alpha());
        let bare = Design::builder(rule_base, alpha());
        assert_eq!(bare.clone().build().err(), Some(Error::Missing("gain_centres")));
        let cases = [
            (bare.clone().gain_spreads(1.0).gain_credits(1.0), "gain_centres"),
            (bare.clone().gain_centres(1.0).gain_credits(1.0), "gain_spreads"),
            (bare.clone().gain_centres(1.0).gain_spreads(1.0), "gain_credits"),
        ];
        for (builder, name) in cases {
            assert_eq!(builder.build().err(), Some(Error::Missing(name)));
        }
        let gains = bare.gain_centres(1.0).gain_spreads(1.0).gain_credits(1.0);
        let cases = [
            (
                gains.clone().bound_spreads(1.0).bound_credits(1.0).deadzone(0.0),
                "bound_centres",
            ),
            (
                gains.clone().bound_centres(1.0).bound_credits(1.0).deadzone(0.0),
                "bound_spreads",
            ),
            (
                gains.clone().bound_centres(1.0).bound_spreads(1.0).deadzone(0.0),
                "bound_credits",
            ),
            (
                gains.bound_centres(1.0).bound_spreads(1.0).bound_credits(1.0),
                "deadzone",
            ),
        ];
        for (builder, name) in cases {
            assert_eq!(builder.build().err(), Some(Error::Missing(name)));
        }
        // Invalid values keep the errors of the parts, naming the argument.
        assert_eq!(
            full.clone().gain_centres(-1.0).build().err(),
            Some(Error::NonPositive("gain on theta_c"))
        );
        assert_eq!(
            full.clone().deadzone(f64::NAN).build().err(),
            Some(Error::NonFinite("deadzone d0"))
        );
        // γ* of α = (4, 4) with Q = I is sqrt(1/12) = 0.289: the peak of (1 + ω²)/(4 + ω²)², at ω² = 2.
        let Err(Error::Infeasible { rho, gamma_star }) = full.rho(0.2).build() else {
            panic!("rho = 0.2 is below gamma*");
        };
        assert_eq!(rho, 0.2);
        assert!((gamma_star - (1.0_f64 / 12.0).sqrt()).abs() < 1e-9, "{gamma_star}");
    }

    #[test]
    fn per_subsystem_values_replace_the_shared_ones() {
        let (a, b) = labels();
        let first = Grid::new(&[0, 3], &[&a, &b]).unwrap();
        let second = GridRuleBase::new(&[2, 1], &[&a, &b]).unwrap();
        let gains = Gains {
            centres: Vector2::new(1.0, 2.0),
            spreads: Vector2::new(3.0, 4.0),
            credits: Matrix2::new(5.0, 6.0, 7.0, 8.0),
        };
        let p = Matrix2::new(2.0, 0.5, 0.5, 1.0);
        let design = required(first.clone(), alpha())
            .rule_bases(Vector2::new(first.clone(), second.clone()))
            .gains(gains.clone())
            .riccati(Vector2::new(p, p * 2.0))
            .build()
            .unwrap();
        assert_eq!(
            (design.rule_base(0), design.rule_base(1)),
            (Some(&first), Some(&second))
        );
        assert!(!design.shared_rule_base());
        assert_eq!(design.gains(), &gains);
        assert_eq!(design.riccati(1), Some(&(p * 2.0)));
        // Q_i per subsystem: each P_i is (35) with its own Q_i.
        let weights = Vector2::new(Matrix2::identity(), Matrix2::new(3.0, 1.0, 1.0, 2.0));
        let design = required(first, alpha()).q_each(weights).build().unwrap();
        for i in 0..2 {
            let a = riccati::companion(&alpha().column(i).into_owned()).unwrap();
            let solved = riccati::solve(&a, &riccati::input_vector(U2), &weights[i], 0.5)
                .unwrap()
                .p;
            assert_eq!(design.riccati(i), Some(&solved));
        }
        assert_ne!(design.riccati(1), required(second, alpha()).build().unwrap().riccati(1));
    }

    #[test]
    fn runtime_sizes_that_disagree_name_the_argument() {
        let (a, b) = labels();
        let base = GridRuleBase::<f64, Dyn, Dyn, Dyn>::new(&[0, 1], &[&a, &b]).unwrap();
        let alpha = DMatrix::from_column_slice(2, 2, alpha().as_slice());
        let one_q = DVector::from_element(1, DMatrix::identity(2, 2));
        assert_eq!(
            required(base.clone(), alpha.clone()).q_each(one_q).build().err(),
            Some(Error::Dimension {
                name: "q (one Q_i per subsystem)",
                expected: 2,
                found: 1
            })
        );
        let three_bases = DVector::from_element(3, base.clone());
        assert_eq!(
            required(base, alpha).rule_bases(three_bases).build().err(),
            Some(Error::Dimension {
                name: "alpha (subsystems)",
                expected: 3,
                found: 2
            })
        );
    }

    #[test]
    fn runtime_sizes_build_the_same_controller_bit_for_bit() {
        let (a, b) = labels();
        let fixed_base = GridRuleBase::new(&[0, 3], &[&a, &b]).unwrap();
        let dyn_base = GridRuleBase::<f64, Dyn, Dyn, Dyn>::new(&[0, 3], &[&a, &b]).unwrap();
        let mut fixed: Fixed = required(fixed_base, alpha()).rho(0.9).controller().unwrap();
        let mut runtime = required(dyn_base, DMatrix::from_column_slice(2, 2, alpha().as_slice()))
            .rho(0.9)
            .controller()
            .unwrap();
        for k in 0..50 {
            let t = f64::from(k) * 1e-2;
            let x = Matrix2::new(0.3 * t.sin(), -0.2, 0.1 * t, 0.4 * t.cos());
            let reference = Reference {
                trajectory: Matrix2::zeros(),
                feedforward: Vector2::new(t, -t),
            };
            let runtime_reference = Reference {
                trajectory: DMatrix::zeros(2, 2),
                feedforward: DVector::from_column_slice(reference.feedforward.as_slice()),
            };
            let u = fixed.step(&x, &reference, 1e-3).unwrap().u.into_owned();
            let x = DMatrix::from_column_slice(2, 2, x.as_slice());
            let v = runtime.step(&x, &runtime_reference, 1e-3).unwrap().u.clone();
            assert_eq!(u.as_slice(), v.as_slice());
        }
    }
}
