//! The scalar type of every computation: `f32` or `f64`.

use nalgebra::RealField;

/// A real scalar the crate computes with: `f32` for firmware, `f64` for design and simulation.
///
/// A blanket alias of nalgebra's [`RealField`] plus `Copy`, with two conversions that cannot fail for the
/// floating-point types.
pub trait Real: RealField + Copy {
    /// The constant `value`, rounded to this type.
    #[inline(always)]
    fn lit(value: f64) -> Self {
        nalgebra::convert(value)
    }

    /// The value as `f64` (exact for `f32` and `f64`), for error messages and reports.
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self.to_subset().unwrap_or(f64::NAN)
    }
}

impl<T: RealField + Copy> Real for T {}
