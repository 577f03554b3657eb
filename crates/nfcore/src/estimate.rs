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

use crate::linalg::{dot, dots};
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

/// How many dot products with one vector [`layer_dots`] sums in one pass: with `std` four (eight running sums
/// each, in AVX2 registers), on `no_std` targets two, so that the running sums stay in a small FPU's registers.
pub(crate) const DOT_GROUP: usize = if cfg!(feature = "std") { 4 } else { 2 };

/// The dot products `column(t) · a` for `t` in `0..count`, passed to `out(t, value)`, in passes over `a` of up to
/// [`DOT_GROUP`] columns: the layer-3 sums of (25) and (27) that share one firing-strength vector, with the bits
/// of [`dot`] one at a time.
#[inline(always)]
pub(crate) fn layer_dots<'a, T: Real + 'a, M: Dim>(
    a: &[T],
    count: usize,
    column: impl Fn(usize) -> &'a [T],
    mut out: impl FnMut(usize, T),
) {
    let mut start = 0;
    while start < count {
        let group = (count - start).min(DOT_GROUP);
        let c = |k: usize| column(start + k);
        let mut values = [T::zero(); 4];
        match group {
            1 => values[0] = dot::<T, M>(c(0), a),
            2 => values[..2].copy_from_slice(&dots::<T, M, 2>([c(0), c(1)], a)),
            3 => values[..3].copy_from_slice(&dots::<T, M, 3>([c(0), c(1), c(2)], a)),
            _ => values = dots::<T, M, 4>([c(0), c(1), c(2), c(3)], a),
        }
        for (k, &value) in values.iter().take(group).enumerate() {
            out(start + k, value);
        }
        start += group;
    }
}

/// f̂_i = θc_i · a_i − θa_i · s_i, (25) with (27), from `θc_i · a_i` computed already (by [`layer_dots`]);
/// `spreads = None` when θa and its adaptation are zero, so the spread term is known to vanish and is skipped.
#[inline(always)]
pub(crate) fn f_hat_from<T: Real, M: Dim>(centre_dot: T, spreads: Option<(&[T], &[T])>) -> T {
    let mut f = centre_dot;
    if let Some((theta_a, s)) = spreads {
        f -= dot::<T, M>(theta_a, s);
    }
    f
}

/// Ĝ_ij of (27), (30) from `ω_ij · a_i` computed already (by [`layer_dots`]), as [`g_hat_entry`] adds `δ_ij`.
#[inline(always)]
pub(crate) fn g_hat_from<T: Real>(credit_dot: T, diagonal: bool) -> T {
    if diagonal { credit_dot + T::one() } else { credit_dot }
}

/// Ĝ_ij = ω_ij · a_i + δ_ij, (27) on the diagonal and (30) off it.
#[inline(always)]
pub(crate) fn g_hat_entry<T: Real, M: Dim>(omega_ij: &[T], a: &[T], diagonal: bool) -> T {
    g_hat_from(dot::<T, M>(omega_ij, a), diagonal)
}

/// The regressor w_i of (34), block by block: the sign of the θc block, multiplied into its gain.
///
/// The θc block is `−a_i`, the θa block `+s_i`, the ω_ij block `a_i u_j`. Folding the sign into the gain is
/// exact in floating point (`(−g)·a = −(g·a)`).
#[inline(always)]
pub(crate) fn centre_gain<T: Real>(gain: T) -> T {
    -gain
}
