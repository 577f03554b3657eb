//! Small dense kernels for the n × n decoupling matrix, written for the control path: in place, bounded
//! iteration counts, no allocation, no panic, and no dimension arithmetic in the bounds.

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector};

use crate::real::Real;

/// Cyclic Jacobi sweeps that diagonalise a symmetric matrix in place; at most this many sweeps.
const JACOBI_SWEEPS: usize = 32;

/// Eigen-decomposition of the symmetric matrix `s` by cyclic Jacobi rotations.
///
/// On return the diagonal of `s` holds the eigenvalues and the columns of `vectors` the eigenvectors, so that the
/// input equals `V diag(λ) Vᵀ`. Jacobi is exact for `n = 2` after one rotation and converges quadratically; the
/// sweep count is bounded, so a pathological input degrades accuracy instead of looping.
pub(crate) fn symmetric_eigen<T: Real, N: Dim>(s: &mut OMatrix<T, N, N>, vectors: &mut OMatrix<T, N, N>)
where
    DefaultAllocator: Allocator<N, N>,
{
    let n = s.nrows();
    vectors.fill_with_identity();
    for _ in 0..JACOBI_SWEEPS {
        let mut off = T::zero();
        let mut scale = T::zero();
        for i in 0..n {
            for j in 0..n {
                let v = s[(i, j)] * s[(i, j)];
                if i == j {
                    scale += v;
                } else {
                    off += v;
                }
            }
        }
        if off <= T::default_epsilon() * T::default_epsilon() * scale || off == T::zero() {
            return;
        }
        for p in 0..n {
            for q in (p + 1)..n {
                let apq = s[(p, q)];
                if apq == T::zero() {
                    continue;
                }
                // The rotation that zeroes s[p][q] (Golub & Van Loan, Algorithm 8.4.1).
                let tau = (s[(q, q)] - s[(p, p)]) / (T::lit(2.0) * apq);
                let t = tau.signum() / (tau.abs() + (T::one() + tau * tau).sqrt());
                let t = if tau == T::zero() { T::one() } else { t };
                let c = T::one() / (T::one() + t * t).sqrt();
                let sn = t * c;
                for k in 0..n {
                    let (skp, skq) = (s[(k, p)], s[(k, q)]);
                    s[(k, p)] = c * skp - sn * skq;
                    s[(k, q)] = sn * skp + c * skq;
                }
                for k in 0..n {
                    let (spk, sqk) = (s[(p, k)], s[(q, k)]);
                    s[(p, k)] = c * spk - sn * sqk;
                    s[(q, k)] = sn * spk + c * sqk;
                }
                for k in 0..n {
                    let (vkp, vkq) = (vectors[(k, p)], vectors[(k, q)]);
                    vectors[(k, p)] = c * vkp - sn * vkq;
                    vectors[(k, q)] = sn * vkp + c * vkq;
                }
            }
        }
    }
}

/// The smallest eigenvalue of the symmetric matrix `s` (consumed as scratch).
pub(crate) fn min_eigenvalue<T: Real, N: Dim>(s: &mut OMatrix<T, N, N>, vectors: &mut OMatrix<T, N, N>) -> T
where
    DefaultAllocator: Allocator<N, N>,
{
    symmetric_eigen(s, vectors);
    (0..s.nrows())
        .map(|i| s[(i, i)])
        .fold(T::max_value().unwrap_or(T::one()), |m, v| m.min(v))
}

/// The dot product `x · y` of two `M`-vectors given as slices, summed in exactly the order of nalgebra's
/// `Matrix::dot` for an `M × 1` column (so results agree bit for bit), but over slices, which vectorises:
/// eight running sums over the 8-blocks, combined as (0+4), (1+5), (2+6), (3+7), then the remainder in turn;
/// nalgebra's own special cases for `M` fixed at 2, 3 and 4. With `std`, vectors of [`WIDE`] or more entries
/// take a copy compiled for AVX2 and AVX-512 as well, chosen at run time (the same operations in the same order:
/// the same bits); shorter ones stay inline, where a dispatched call would cost more than it saves.
#[inline(always)]
pub(crate) fn dot<T: Real, M: Dim>(x: &[T], y: &[T]) -> T {
    let [value] = dots::<T, M, 1>([x], y);
    value
}

/// The dot products `x_g · y` of `G` vectors with one vector `y`, in one pass over `y`: each summed as [`dot`]
/// describes (its own eight running sums, combined in the same order), so every result has the bits of the
/// product taken alone, while `y` is loaded once for all `G`. (Vectors of another length than `y` pair their
/// 8-blocks and their remainders separately, as nalgebra's order does; the controller's are all `m` long.)
#[inline(always)]
pub(crate) fn dots<T: Real, M: Dim, const G: usize>(xs: [&[T]; G], y: &[T]) -> [T; G] {
    let mut out = [T::zero(); G];
    if let Some(size @ 2..=4) = M::try_to_usize() {
        for (out, x) in out.iter_mut().zip(xs) {
            *out = small_dot(size, x, y);
        }
        return out;
    }
    // Filled in loops rather than by `array::map`, which is not always inlined.
    let mut blocks: [&[[T; 8]]; G] = [&[]; G];
    let mut rests: [&[T]; G] = [&[]; G];
    for ((blocks, rest), x) in blocks.iter_mut().zip(rests.iter_mut()).zip(xs) {
        (*blocks, *rest) = x.as_chunks::<8>();
    }
    let (y_blocks, y_rest) = y.as_chunks::<8>();
    let sums = if cfg!(feature = "std") && y.len() >= WIDE {
        running_sums_dispatched::<T, G>(blocks, y_blocks)
    } else {
        running_sums::<T, G>(blocks, y_blocks)
    };
    for ((out, sums), x_rest) in out.iter_mut().zip(&sums).zip(rests) {
        let [a0, a1, a2, a3, a4, a5, a6, a7] = *sums;
        let mut res = T::zero();
        res += a0 + a4;
        res += a1 + a5;
        res += a2 + a6;
        res += a3 + a7;
        for (&xv, &yv) in x_rest.iter().zip(y_rest) {
            res += xv * yv;
        }
        *out = res;
    }
    out
}

/// nalgebra's `dot` for `M` fixed at `size` = 2, 3 or 4 (slices of another length take the blocked sum).
#[inline(always)]
fn small_dot<T: Real>(size: usize, x: &[T], y: &[T]) -> T {
    match (size, x, y) {
        (2, [x0, x1], [y0, y1]) => *x0 * *y0 + *x1 * *y1,
        (3, [x0, x1, x2], [y0, y1, y2]) => *x0 * *y0 + *x1 * *y1 + *x2 * *y2,
        (4, [x0, x1, x2, x3], [y0, y1, y2, y3]) => {
            let (a, b, c, d) = (*x0 * *y0, *x1 * *y1, *x2 * *y2, *x3 * *y3);
            (a + c) + (b + d)
        }
        _ => dots::<T, nalgebra::Dyn, 1>([x], y)[0],
    }
}

/// The length from which [`dots`] dispatches at run time: from two 8-blocks, where the wider vectors save more
/// than the call costs (the pendulum's 25 rules included).
const WIDE: usize = 16;

/// [`running_sums`], compiled for the CPU found at run time. Returning the running sums, rather than combining
/// them here, keeps the loop in full-width vector registers: combined in the same function, the combination's
/// pairs (0+4), (1+5), … lead the compiler to keep the sums in 2-lane halves.
#[cfg_attr(
    feature = "std",
    multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx512f+avx512vl"))
)]
#[cfg_attr(feature = "std", inline(always))] // The dispatcher, into the step's copy (see `controller::measured_step`).
fn running_sums_dispatched<T: Real, const G: usize>(xs: [&[[T; 8]]; G], ys: &[[T; 8]]) -> [[T; 8]; G] {
    running_sums::<T, G>(xs, ys)
}

/// The eight running sums of [`dots`] of each of `G` vectors with `ys`, over their common 8-blocks.
///
/// Up to four vectors as long as `ys` go through one zipped loop (no bounds test per block); any other case one
/// vector at a time.
#[inline(always)]
fn running_sums<T: Real, const G: usize>(xs: [&[[T; 8]]; G], ys: &[[T; 8]]) -> [[T; 8]; G] {
    #[inline(always)]
    fn add<T: Real>(acc: &mut [T; 8], x: &[T; 8], y: &[T; 8]) {
        for ((acc, &xv), &yv) in acc.iter_mut().zip(x).zip(y) {
            *acc += xv * yv;
        }
    }
    let mut acc = [[T::zero(); 8]; G];
    let same = xs.iter().all(|x| x.len() == ys.len());
    match (same, xs.as_slice(), acc.as_mut_slice()) {
        (_, [x0], [a0]) => {
            for (x0, y) in x0.iter().zip(ys) {
                add(a0, x0, y);
            }
        }
        (true, [x0, x1], [a0, a1]) => {
            for ((x0, x1), y) in x0.iter().zip(*x1).zip(ys) {
                add(a0, x0, y);
                add(a1, x1, y);
            }
        }
        (true, [x0, x1, x2], [a0, a1, a2]) => {
            for (((x0, x1), x2), y) in x0.iter().zip(*x1).zip(*x2).zip(ys) {
                add(a0, x0, y);
                add(a1, x1, y);
                add(a2, x2, y);
            }
        }
        (true, [x0, x1, x2, x3], [a0, a1, a2, a3]) => {
            for ((((x0, x1), x2), x3), y) in x0.iter().zip(*x1).zip(*x2).zip(*x3).zip(ys) {
                add(a0, x0, y);
                add(a1, x1, y);
                add(a2, x2, y);
                add(a3, x3, y);
            }
        }
        (_, xs, acc) => {
            for (acc, x) in acc.iter_mut().zip(xs) {
                for (x, y) in x.iter().zip(ys) {
                    add(acc, x, y);
                }
            }
        }
    }
    acc
}

/// Solves `a x = rhs` in place by Gaussian elimination with partial pivoting: `rhs` becomes `x`, `a` is destroyed.
///
/// Returns `false` if a pivot is zero or not finite (singular `a`), leaving `rhs` partly reduced.
#[cfg_attr(feature = "std", inline(always))] // Into the dispatched step (see `controller::measured_step`).
pub(crate) fn solve_in_place<T: Real, N: Dim>(a: &mut OMatrix<T, N, N>, rhs: &mut OVector<T, N>) -> bool
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    let n = a.nrows();
    for col in 0..n {
        let mut pivot = col;
        for row in (col + 1)..n {
            if a[(row, col)].abs() > a[(pivot, col)].abs() {
                pivot = row;
            }
        }
        let p = a[(pivot, col)];
        if p == T::zero() || !p.is_finite() {
            return false;
        }
        if pivot != col {
            a.swap_rows(pivot, col);
            rhs.swap_rows(pivot, col);
        }
        for row in (col + 1)..n {
            let factor = a[(row, col)] / p;
            if factor != T::zero() {
                for k in col..n {
                    let v = a[(col, k)];
                    a[(row, k)] -= factor * v;
                }
                let v = rhs[col];
                rhs[row] -= factor * v;
            }
        }
    }
    for col in (0..n).rev() {
        let mut acc = rhs[col];
        for k in (col + 1)..n {
            acc -= a[(col, k)] * rhs[k];
        }
        rhs[col] = acc / a[(col, col)];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    #[test]
    fn jacobi_reconstructs_a_symmetric_matrix() {
        let m = Matrix3::new(4.0, 1.0, -2.0, 1.0, 2.0, 0.5, -2.0, 0.5, -3.0);
        let (mut d, mut v) = (m, Matrix3::zeros());
        symmetric_eigen(&mut d, &mut v);
        let rebuilt = v * Matrix3::from_diagonal(&d.diagonal()) * v.transpose();
        assert!((rebuilt - m).norm() < 1e-12);
        let reference = m.symmetric_eigen().eigenvalues;
        let min = reference.iter().fold(f64::INFINITY, |a, &b| a.min(b));
        assert!((min_eigenvalue(&mut m.clone(), &mut v) - min).abs() < 1e-12);
    }

    #[test]
    fn fused_dot_products_have_the_bits_of_nalgebra_one_at_a_time() {
        use nalgebra::{Const, DVector, Dyn};
        for len in [0usize, 1, 2, 3, 4, 7, 8, 9, 25, 63, 64, 65, 256, 300] {
            let v = |seed: usize| -> DVector<f64> {
                DVector::from_fn(len, |k, _| {
                    ((k * 7919 + seed * 104_729) % 2001) as f64 / 997.0 - 1.0 + 1e-9 * k as f64
                })
            };
            let (y, x0, x1, x2, x3) = (v(1), v(2), v(3), v(4), v(5));
            let xs = [&x0, &x1, &x2, &x3];
            let reference = xs.map(|x| x.dot(&y).to_bits());
            let fused = dots::<f64, Dyn, 4>(xs.map(|x| x.as_slice()), y.as_slice());
            assert_eq!(fused.map(f64::to_bits), reference, "length {len}");
            let [a, b] = dots::<f64, Dyn, 2>([x2.as_slice(), x3.as_slice()], y.as_slice());
            assert_eq!([a.to_bits(), b.to_bits()], [reference[2], reference[3]], "length {len}");
            assert_eq!(dot::<f64, Dyn>(x1.as_slice(), y.as_slice()).to_bits(), reference[1]);
            if len == 3 {
                let fixed = |x: &DVector<f64>| nalgebra::Vector3::from_column_slice(x.as_slice());
                let reference = fixed(&x0).dot(&fixed(&y)).to_bits();
                let [value] = dots::<f64, Const<3>, 1>([x0.as_slice()], y.as_slice());
                assert_eq!(value.to_bits(), reference);
            }
        }
    }

    #[test]
    fn elimination_solves_and_detects_singularity() {
        let a = Matrix3::new(0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0);
        let x = Vector3::new(1.0, -2.0, 0.5);
        let mut rhs = a * x;
        assert!(solve_in_place(&mut a.clone(), &mut rhs));
        assert!((rhs - x).norm() < 1e-12);
        let singular = Matrix3::new(1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 1.0, 1.0);
        assert!(!solve_in_place(&mut singular.clone(), &mut Vector3::zeros()));
    }
}
