//! The design both experiments build: α_i of (24), P_i of (35) from Q = q I and ρ, one rule base for every
//! subsystem, the TYPE III (b = 2) consequent shape and component-wise projection; each experiment gives its
//! numbers.

use nalgebra::{DefaultAllocator, Dim, DimMin, DimMul, OMatrix, OVector, U1};
use nfcore::dims::{ControllerAllocator, dim};
use nfcore::riccati::subsystem_solutions;
use nfcore::{Bounds, Design, Gains, GridRuleBase, Projection, Real, Result, Settings, Shape, Supervisor};

/// One experiment's numbers, in `f64`: rounded to `T` where the design is built.
pub(crate) struct Setup {
    /// The number of subsystems `n`.
    pub subsystems: usize,
    /// α of (24), the same for every subsystem; its length is the order `p`.
    pub alpha: [f64; 2],
    /// Q = q I of (35).
    pub q: f64,
    /// The attenuation level ρ.
    pub rho: f64,
    /// `(R_i^(c))⁻¹`, the same for every subsystem.
    pub gain_centres: f64,
    /// `(R_i^(a))⁻¹`, the same for every subsystem.
    pub gain_spreads: f64,
    /// `(R_i^(j))⁻¹` for `j = i` and for `j ≠ i`.
    pub gain_credits: [f64; 2],
    /// The box M and ε*.
    pub bounds: Bounds<f64>,
    /// The supervisor's eigenvalue floor δ (G is symmetric positive definite in both plants).
    pub delta: f64,
    /// The symmetric-G variant (39).
    pub symmetric: bool,
    /// Whether θa adapts.
    pub adapt_spreads: bool,
}

impl Setup {
    /// The design with deadzone `deadzone` and the rule base `rule_base` shared by every subsystem, with fixed or
    /// runtime sizes.
    ///
    /// # Errors
    /// [`nfcore::Error::Dimension`] for fixed sizes other than the experiment's; `rule_base`'s errors.
    pub(crate) fn design<T, N, P, K, L, M>(
        &self,
        deadzone: T,
        rule_base: impl FnOnce() -> Result<GridRuleBase<T, K, L, M>>,
    ) -> Result<Design<T, N, P, K, L, M>>
    where
        T: Real,
        N: DimMul<N>,
        P: DimMin<P, Output = P>,
        K: Dim,
        L: Dim,
        M: Dim,
        DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
    {
        let (n, p) = (
            dim::<N>("subsystems", self.subsystems)?,
            dim::<P>("order", self.alpha.len())?,
        );
        let alpha = OMatrix::<T, P, N>::from_fn_generic(p, n, |r, _| T::lit(self.alpha[r]));
        let q = OMatrix::<T, P, P>::identity_generic(p, p) * T::lit(self.q);
        let riccati = subsystem_solutions(&alpha, &q, T::lit(self.rho))?;
        let base = rule_base()?;
        let [own, other] = self.gain_credits;
        let b = self.bounds;
        Design::new(
            OVector::<_, N>::from_fn_generic(n, U1, |_, _| base.clone()),
            Shape::TypeIII { b: T::lit(2.0) },
            alpha,
            riccati,
            Gains {
                centres: OVector::<T, N>::from_element_generic(n, U1, T::lit(self.gain_centres)),
                spreads: OVector::<T, N>::from_element_generic(n, U1, T::lit(self.gain_spreads)),
                credits: OMatrix::<T, N, N>::from_fn_generic(n, n, |r, c| T::lit(if r == c { own } else { other })),
            },
            Settings {
                bounds: Bounds {
                    centres: T::lit(b.centres),
                    spreads: T::lit(b.spreads),
                    credits: T::lit(b.credits),
                    boundary_layer: T::lit(b.boundary_layer),
                },
                deadzone,
                supervisor: Supervisor::SymmetricPositiveDefinite {
                    delta: T::lit(self.delta),
                },
                projection: Projection::Componentwise,
                symmetric: self.symmetric,
                adapt_spreads: self.adapt_spreads,
            },
        )
    }
}
