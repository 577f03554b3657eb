//! Layer 3 of the network (§4.2): the estimates f̂_i and Ĝ_ij from the firing strengths, and the regressor w_i
//! that the adaptation law (34) multiplies by σ_i.
//!
//! ```text
//! f̂_i  = θc_i · a_i − θa_i · s_i,     s_i = a_i L⁻¹(a_i)                     (25), (27)
//! Ĝ_ij = ω_ij · a_i + δ_ij                                                    (27), (30)
//! w_i  = (−a_i, s_i, a_i u_1, …, a_i u_n)                                     (34)
//! ```
//!
//! Layer buffers (the firing strengths `a`, the spread regressors `s`, the columns of θc, θa and ω) are laid out
//! `m × columns`, column-major; [`layer_column`] cuts one column out without an index panic.

use nalgebra::Dim;

use crate::linalg::dot;
use crate::real::Real;

/// Column `c` of a buffer laid out `m × columns` (empty if out of range).
#[inline(always)]
pub(crate) fn layer_column<T>(buffer: &[T], m: usize, c: usize) -> &[T] {
    buffer.get(c * m..(c + 1) * m).unwrap_or(&[])
}

/// The column of the layer-2 buffers that subsystem `i` reads: 0 when every subsystem shares one rule base
/// (evaluated once per step), else `i`.
#[inline(always)]
pub(crate) fn strength_column(shared: bool, i: usize) -> usize {
    if shared { 0 } else { i }
}

/// f̂_i = θc_i · a_i − θa_i · s_i, (25) with (27); `spreads = None` when θa and its adaptation are zero, so the
/// spread term is known to vanish and is skipped.
#[inline(always)]
pub(crate) fn f_hat<T: Real, M: Dim>(theta_c: &[T], a: &[T], spreads: Option<(&[T], &[T])>) -> T {
    let mut f = dot::<T, M>(theta_c, a);
    if let Some((theta_a, s)) = spreads {
        f -= dot::<T, M>(theta_a, s);
    }
    f
}

/// Ĝ_ij = ω_ij · a_i + δ_ij, (27) on the diagonal and (30) off it.
#[inline(always)]
pub(crate) fn g_hat_entry<T: Real, M: Dim>(omega_ij: &[T], a: &[T], diagonal: bool) -> T {
    let g = dot::<T, M>(omega_ij, a);
    if diagonal { g + T::one() } else { g }
}

/// The regressor w_i of (34), block by block: the sign of the θc block, multiplied into its gain.
///
/// The θc block is `−a_i`, the θa block `+s_i`, the ω_ij block `a_i u_j`. Folding the sign into the gain is
/// exact in floating point (`(−g)·a = −(g·a)`).
#[inline(always)]
pub(crate) fn centre_gain<T: Real>(gain: T) -> T {
    -gain
}
