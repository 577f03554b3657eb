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
