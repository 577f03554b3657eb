//! The controller's design: everything chosen once and validated once (rule bases, α, P, gains, bounds,
//! deadzone, supervisor), kept apart from what is learned ([`crate::Parameters`]).

use nalgebra::{Cholesky, DefaultAllocator, Dim, DimMul, OMatrix, OVector};

use crate::adaptation::{Bounds, Deadzone, Projection};
use crate::dims::ControllerAllocator;
use crate::error::{Error, Result, all_finite, positive, same_size};
use crate::hurwitz::check_hurwitz;
use crate::membership::Shape;
use crate::real::Real;
use crate::rule_base::GridRuleBase;
use crate::supervisor::Supervisor;

/// The adaptation gains `R_i⁻¹` of (34), one per block (the blocks are diagonal, `R = r I`, gain `1/r`).
#[derive(Clone, Debug, PartialEq)]
pub struct Gains<T, N>
where
    T: Real,
    N: Dim,
    DefaultAllocator: nalgebra::allocator::Allocator<N> + nalgebra::allocator::Allocator<N, N>,
{
    /// `(R_i^(c))⁻¹` for θc_i.
    pub centres: OVector<T, N>,
    /// `(R_i^(a))⁻¹` for θa_i (unused while spreads are not adapted).
    pub spreads: OVector<T, N>,
    /// Entry `(i, j)` is `(R_i^(j))⁻¹` for ω_ij; symmetric for the symmetric variant (`R_i^(j) = R_j^(i)`).
    pub credits: OMatrix<T, N, N>,
}

/// The scalar settings of a design.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings<T> {
    /// The parameter box M and boundary layer ε* (36)-(37).
    pub bounds: Bounds<T>,
    /// The deadzone size `d_0` of (36).
    pub deadzone: T,
    /// The nonsingularity supervisor.
    pub supervisor: Supervisor<T>,
    /// Component-wise or radial projection.
    pub projection: Projection,
    /// The symmetric-G variant (39): one shared rule base, ω_ij = ω_ji kept exactly.
    pub symmetric: bool,
    /// Whether θa (the spread differences a_LR) adapts; the robot example keeps them at 0.
    pub adapt_spreads: bool,
}

/// A validated design for `N` subsystems of relative degree `P` with grid rule bases of `K` inputs, `L` labels
/// and `M` rules.
#[derive(Clone, Debug, PartialEq)]
pub struct Design<T, N, P, K, L, M>
where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    pub(crate) rule_bases: OVector<GridRuleBase<T, K, L, M>, N>,
    pub(crate) shared: bool,
    pub(crate) shape: Shape<T>,
    pub(crate) alpha: OMatrix<T, P, N>,
    pub(crate) riccati: OVector<OMatrix<T, P, P>, N>,
    pub(crate) gains: Gains<T, N>,
    pub(crate) bounds: Bounds<T>,
    pub(crate) deadzone: Deadzone<T>,
    pub(crate) supervisor: Supervisor<T>,
    pub(crate) projection: Projection,
    pub(crate) symmetric: bool,
    pub(crate) adapt_spreads: bool,
}

impl<T, N, P, K, L, M> Design<T, N, P, K, L, M>
where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    /// A design from its parts.
    ///
    /// - `rule_bases`: the x-rule base of each subsystem; each reads the state `x = (x_1, …, x_n)`,
    ///   `x_i = (y_i, …, y_i^(p−1))`, flattened in that order. Equal rule bases are evaluated once per step.
    /// - `shape`: the consequent shape whose inverse gives the spread regressor `s_i = a_i L⁻¹(a_i)`.
    /// - `alpha`: column `i` is α_i of (24), `α_i1` multiplying the position error.
    /// - `riccati`: `P_i` of (35) (see [`crate::riccati`]), symmetric positive definite.
    ///
    /// # Errors
    /// [`Error::Dimension`] when a rule base's rule count differs from `M` or reads beyond the state,
    /// [`Error::OutOfRange`] for sizes beyond the ceilings of [`crate::limits`],
    /// [`Error::NonFinite`]/[`Error::NonPositive`] for α, gains and bounds, [`Error::NotHurwitzRoot`] naming the
    /// subsystem and the root for error dynamics (24) that are not stable, [`Error::Inconsistent`] for a
    /// non-symmetric or indefinite `P_i`, and for a symmetric variant without a shared rule base or with
    /// `R_i^(j) ≠ R_j^(i)`.
    pub fn new(
        rule_bases: OVector<GridRuleBase<T, K, L, M>, N>,
        shape: Shape<T>,
        alpha: OMatrix<T, P, N>,
        riccati: OVector<OMatrix<T, P, P>, N>,
        gains: Gains<T, N>,
        settings: Settings<T>,
    ) -> Result<Self> {
        let n = rule_bases.len();
        let p = alpha.nrows();
        if n == 0 {
            return Err(Error::NonPositive("number of subsystems"));
        }
        if p == 0 {
            return Err(Error::NonPositive("relative degree p"));
        }
        let rules = rule_bases.iter().map(|rb| rb.rules()).next().unwrap_or(0);
        crate::limits::check_controller(n, p, rules)?;
        same_size("alpha (subsystems)", n, alpha.ncols())?;
        same_size("riccati P (subsystems)", n, riccati.len())?;
        same_size("gains (subsystems)", n, gains.centres.len())?;
        for rb in rule_bases.iter() {
            same_size("rules of every rule base", rules, rb.rules())?;
            if rb.min_state_len() > n * p {
                return Err(Error::Dimension {
                    name: "rule base input index (state length n*p)",
                    expected: n * p,
                    found: rb.min_state_len(),
                });
            }
        }
        shape.validate()?;
        all_finite("alpha", alpha.iter())?;
        for &a in alpha.iter() {
            positive("alpha", a)?;
        }
        for (i, column) in alpha.column_iter().enumerate() {
            check_hurwitz(&column.into_owned(), i)?;
        }
        for pm in riccati.iter() {
            same_size("riccati P (order p)", p, pm.nrows())?;
            same_size("riccati P (order p)", p, pm.ncols())?;
            all_finite("riccati P", pm.iter())?;
            let asymmetry = (pm - pm.transpose()).amax();
            if asymmetry > T::lit(1e-9) * pm.amax() {
                return Err(Error::Inconsistent("each Riccati solution P_i must be symmetric"));
            }
            if Cholesky::new(pm.clone()).is_none() {
                return Err(Error::Inconsistent(
                    "each Riccati solution P_i must be positive definite",
                ));
            }
        }
        for &g in gains.centres.iter() {
            positive("gain on theta_c", g)?;
        }
        for &g in gains.spreads.iter() {
            positive("gain on theta_a", g)?;
        }
        for &g in gains.credits.iter() {
            positive("gain on omega", g)?;
        }
        same_size("gains.spreads (subsystems)", n, gains.spreads.len())?;
        same_size("gains.credits (subsystems)", n, gains.credits.nrows())?;
        settings.bounds.validate()?;
        settings.supervisor.validate()?;
        let deadzone = Deadzone::new(settings.deadzone)?;
        let shared = rule_bases.iter().all(|rb| Some(rb) == rule_bases.iter().next());
        if settings.symmetric {
            if !shared {
                return Err(Error::Inconsistent(
                    "the symmetric variant (39) needs one rule base shared by all subsystems",
                ));
            }
            if gains.credits != gains.credits.transpose() {
                return Err(Error::Inconsistent(
                    "the symmetric variant (39) needs symmetric credit gains, R_i^(j) = R_j^(i)",
                ));
            }
        }
        Ok(Self {
            rule_bases,
            shared,
            shape,
            alpha,
            riccati,
            gains,
            bounds: settings.bounds,
            deadzone,
            supervisor: settings.supervisor,
            projection: settings.projection,
            symmetric: settings.symmetric,
            adapt_spreads: settings.adapt_spreads,
        })
    }

    /// The number of subsystems `n`.
    pub fn subsystems(&self) -> usize {
        self.rule_bases.len()
    }

    /// The relative degree `p`.
    pub fn order(&self) -> usize {
        self.alpha.nrows()
    }

    /// The number of rules `m` of each rule base.
    pub fn rules(&self) -> usize {
        self.rule_bases.iter().next().map_or(0, |rb| rb.rules())
    }

    /// The rule base of subsystem `i`.
    pub fn rule_base(&self, i: usize) -> Option<&GridRuleBase<T, K, L, M>> {
        self.rule_bases.get(i)
    }

    /// Whether all subsystems share one rule base (evaluated once per step).
    pub fn shared_rule_base(&self) -> bool {
        self.shared
    }

    /// The consequent shape.
    pub fn shape(&self) -> Shape<T> {
        self.shape
    }

    /// α of (24), one column per subsystem.
    pub fn alpha(&self) -> &OMatrix<T, P, N> {
        &self.alpha
    }

    /// `P_i` of (35).
    pub fn riccati(&self, i: usize) -> Option<&OMatrix<T, P, P>> {
        self.riccati.get(i)
    }

    /// The adaptation gains.
    pub fn gains(&self) -> &Gains<T, N> {
        &self.gains
    }

    /// The scalar settings.
    pub fn settings(&self) -> Settings<T> {
        Settings {
            bounds: self.bounds,
            deadzone: self.deadzone.size(),
            supervisor: self.supervisor,
            projection: self.projection,
            symmetric: self.symmetric,
            adapt_spreads: self.adapt_spreads,
        }
    }
}
