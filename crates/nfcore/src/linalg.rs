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
/// nalgebra's own special cases for `M` fixed at 2, 3 and 4.
#[inline(always)]
pub(crate) fn dot<T: Real, M: Dim>(x: &[T], y: &[T]) -> T {
    match (M::try_to_usize(), x, y) {
        (Some(2), [x0, x1], [y0, y1]) => return *x0 * *y0 + *x1 * *y1,
        (Some(3), [x0, x1, x2], [y0, y1, y2]) => return *x0 * *y0 + *x1 * *y1 + *x2 * *y2,
        (Some(4), [x0, x1, x2, x3], [y0, y1, y2, y3]) => {
            let (a, b, c, d) = (*x0 * *y0, *x1 * *y1, *x2 * *y2, *x3 * *y3);
            return (a + c) + (b + d);
        }
        _ => {}
    }
    let (x_blocks, x_rest) = x.as_chunks::<8>();
    let (y_blocks, y_rest) = y.as_chunks::<8>();
    let mut acc = [T::zero(); 8];
    for (xs, ys) in x_blocks.iter().zip(y_blocks) {
        for ((acc, &xv), &yv) in acc.iter_mut().zip(xs).zip(ys) {
            *acc += xv * yv;
        }
    }
    let [a0, a1, a2, a3, a4, a5, a6, a7] = acc;
    let mut res = T::zero();
    res += a0 + a4;
    res += a1 + a5;
    res += a2 + a6;
    res += a3 + a7;
    for (&xv, &yv) in x_rest.iter().zip(y_rest) {
        res += xv * yv;
    }
    res
}

/// Solves `a x = rhs` in place by Gaussian elimination with partial pivoting: `rhs` becomes `x`, `a` is destroyed.
///
/// Returns `false` if a pivot is zero or not finite (singular `a`), leaving `rhs` partly reduced.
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
