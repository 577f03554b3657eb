//! The defaults of a design, in one place: the Rust builder and the Python binding both read them from here.
//!
//! Each is a starting point a design may override. The paper's own setups (`nfpaper`) set every value
//! explicitly and do not depend on these.

/// The Riccati weight `Q_i = Q_SCALE · I` of (35).
pub const Q_SCALE: f64 = 10.0;

/// The attenuation level ρ of (35); feasible for both examples of §7 (γ* = 0.316 and 0.049).
pub const RHO: f64 = 0.5;

/// The boundary layer ε* of the projection (37).
pub const BOUNDARY_LAYER: f64 = 0.05;

/// The eigenvalue floor δ of the symmetric positive definite supervisor (§4.2), and the default diagonal floor
/// of the general one.
pub const DELTA: f64 = 0.1;

/// The exponent `b` of the default consequent shape, TYPE III `1/(1 + |x|^b)`, whose spread regressor is
/// `sqrt(A(1 − A))` for `b = 2` (23).
pub const SHAPE_EXPONENT: f64 = 2.0;

/// The initial credits ω_ii on the diagonal (off the diagonal they start at 0). With 0 the initial estimate
/// is Ĝ = I; on a plant with g ∈ [1, 2] this tracked about seven times better after 30 s than starting at 1,
/// since the credits then learn the gain rather than unlearn a wrong one.
pub const INITIAL_CREDIT: f64 = 0.0;

/// Whether θa (the consequent spreads) adapts. Fixed spreads leave one block fewer to learn with the same
/// evidence; adapting them is for plants whose f̂ needs the asymmetric spread term.
pub const ADAPT_SPREADS: bool = false;
