//! Sizes: one implementation over nalgebra dimensions, `Const<N>` (no heap) or `Dyn` (with `alloc`).

use nalgebra::Dim;

use crate::error::{Error, Result};

/// The dimension `D` holding `size` entries: checked against `D`'s value when `D` is fixed.
///
/// # Errors
/// [`Error::Dimension`] if `D` is a `Const` of another size.
pub fn dim<D: Dim>(name: &'static str, size: usize) -> Result<D> {
    match D::try_to_usize() {
        Some(fixed) if fixed != size => Err(Error::Dimension {
            name,
            expected: fixed,
            found: size,
        }),
        _ => Ok(D::from_usize(size)),
    }
}

use nalgebra::allocator::Allocator;
use nalgebra::{DimMul, DimProd};

/// Every storage a controller with `N` subsystems of order `P` and rule bases of `K` inputs, `L` labels and `M`
/// rules needs. Implemented by nalgebra's `DefaultAllocator` for all `Const` sizes, and for `Dyn` with `alloc`;
/// bundling the bounds keeps the generic signatures readable.
pub trait ControllerAllocator<N, P, K, L, M>:
    Allocator<N>
    + Allocator<N, N>
    + Allocator<P>
    + Allocator<P, P>
    + Allocator<P, N>
    + Allocator<K>
    + Allocator<L>
    + Allocator<M>
    + Allocator<M, N>
    + Allocator<M, DimProd<N, N>>
where
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
{
}

impl<A, N, P, K, L, M> ControllerAllocator<N, P, K, L, M> for A
where
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    A: Allocator<N>
        + Allocator<N, N>
        + Allocator<P>
        + Allocator<P, P>
        + Allocator<P, N>
        + Allocator<K>
        + Allocator<L>
        + Allocator<M>
        + Allocator<M, N>
        + Allocator<M, DimProd<N, N>>,
{
}
