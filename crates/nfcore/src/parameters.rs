//! The learned parameters θ_i = (θc_i, θa_i, ω_i1, …, ω_in) of (34): plain data, kept apart from the design so
//! that a checkpoint saves and restores exactly this, bit for bit.

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, DimMul, DimProd, OMatrix};

use crate::dims::dim;
use crate::error::{Result, all_finite, same_size};
use crate::real::Real;

/// The adapted parameters of all `N` subsystems with `M` rules each (docs/design.md §3).
///
/// ```text
/// f̂_i(x)  = θc_i · a_i(x) − θa_i · s_i(x)        θc = ω c_u (the paper's ω^j c^j),  θa = a_LR
/// Ĝ_ij(x) = ω_ij · a_i(x) + δ_ij                 (27), (30)
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Parameters<T, N, M>
where
    T: Real,
    N: DimMul<N>,
    M: Dim,
    DefaultAllocator: Allocator<M, N> + Allocator<M, DimProd<N, N>>,
{
    /// Column `i` is θc_i, the location parameters `ω^j c_u^j` of subsystem `i`.
    pub theta_c: OMatrix<T, M, N>,
    /// Column `i` is θa_i, the spread differences `a_LR^j` of subsystem `i`.
    pub theta_a: OMatrix<T, M, N>,
    /// Column `i·n + j` is ω_ij, the credits that estimate `g_ij`.
    pub omega: OMatrix<T, M, DimProd<N, N>>,
}

impl<T, N, M> Parameters<T, N, M>
where
    T: Real,
    N: DimMul<N>,
    M: Dim,
    DefaultAllocator: Allocator<M, N> + Allocator<M, DimProd<N, N>>,
{
    /// Parameters with every θc and θa equal to zero and every credit ω equal to zero.
    pub fn zeros(subsystems: N, rules: M) -> Self {
        Self {
            theta_c: OMatrix::zeros_generic(rules, subsystems),
            theta_a: OMatrix::zeros_generic(rules, subsystems),
            omega: OMatrix::zeros_generic(rules, subsystems.mul(subsystems)),
        }
    }

    /// Parameters from column-major slices: `theta_c` and `theta_a` are `m × n`, `omega` is `m × n²` with
    /// column `i·n + j` holding ω_ij.
    ///
    /// # Errors
    /// [`crate::Error::Dimension`] for a wrong length or a fixed size that does not match,
    /// [`crate::Error::OutOfRange`] for sizes beyond [`crate::limits`],
    /// [`crate::Error::NonFinite`] for NaN or infinity.
    pub fn from_slices(subsystems: usize, rules: usize, theta_c: &[T], theta_a: &[T], omega: &[T]) -> Result<Self> {
        let n: N = dim("subsystems", subsystems)?;
        let m: M = dim("rules", rules)?;
        crate::limits::at_most("subsystems n", subsystems, crate::limits::MAX_SUBSYSTEMS)?;
        crate::limits::at_most("rules m", rules, crate::limits::MAX_RULES)?;
        let ceiling = crate::limits::MAX_PARAMETERS;
        let per_block = crate::limits::product("parameters (rules * subsystems)", &[rules, subsystems], ceiling)?;
        let credits = crate::limits::product("omega (rules * subsystems^2)", &[per_block, subsystems], ceiling)?;
        same_size("theta_c", per_block, theta_c.len())?;
        same_size("theta_a", per_block, theta_a.len())?;
        same_size("omega", credits, omega.len())?;
        all_finite("theta_c", theta_c)?;
        all_finite("theta_a", theta_a)?;
        all_finite("omega", omega)?;
        Ok(Self {
            theta_c: OMatrix::from_column_slice_generic(m, n, theta_c),
            theta_a: OMatrix::from_column_slice_generic(m, n, theta_a),
            omega: OMatrix::from_column_slice_generic(m, n.mul(n), omega),
        })
    }

    /// The number of subsystems `n`.
    pub fn subsystems(&self) -> usize {
        self.theta_c.ncols()
    }

    /// The number of rules `m`.
    pub fn rules(&self) -> usize {
        self.theta_c.nrows()
    }

    /// The credits ω_ij as a column slice of length `m`, if `i, j < n`.
    pub fn credits(&self, i: usize, j: usize) -> Option<&[T]> {
        let n = self.subsystems();
        if i >= n || j >= n {
            return None;
        }
        let m = self.rules();
        self.omega.as_slice().get((i * n + j) * m..(i * n + j + 1) * m)
    }

    /// The credits ω_ij, mutable, if `i, j < n`.
    pub fn credits_mut(&mut self, i: usize, j: usize) -> Option<&mut [T]> {
        let n = self.subsystems();
        if i >= n || j >= n {
            return None;
        }
        let m = self.rules();
        self.omega.as_mut_slice().get_mut((i * n + j) * m..(i * n + j + 1) * m)
    }

    /// Whether ω_ij = ω_ji holds exactly for every pair, the invariant of the symmetric variant (39).
    pub fn credits_symmetric(&self) -> bool {
        let n = self.subsystems();
        (0..n).all(|i| (0..i).all(|j| self.credits(i, j) == self.credits(j, i)))
    }

    /// The Euclidean norms of θc_i, θa_i and (ω_i1, …, ω_in) of subsystem `i`, for monitoring.
    pub fn norms(&self, i: usize) -> Option<(T, T, T)> {
        let n = self.subsystems();
        if i >= n {
            return None;
        }
        // Each ω_ij is a contiguous column: nalgebra's unrolled dot product sums it (a sequential fold over the
        // 2·256 credits of the robot took as long as the control step).
        let omega = (0..n)
            .filter_map(|j| self.credits(i, j))
            .map(|c| nalgebra::DVectorView::from_slice(c, c.len()).norm_squared())
            .fold(T::zero(), |acc, v| acc + v);
        Some((
            self.theta_c.column(i).norm(),
            self.theta_a.column(i).norm(),
            omega.sqrt(),
        ))
    }
}
