//! A value on its own cache lines: with `std` (the hosts), [`Aligned`] starts on a 64-byte boundary, so that the
//! step's vector loads and stores of its columns do not straddle two lines by where the controller happens to lie
//! in memory, which made the same build's step faster or slower from one process to the next (BENCHMARKS.md,
//! "Buffers on their own cache lines"). The `no_std` targets (no cache, no vector unit) keep the value's own
//! alignment and spend no RAM on padding.

use core::fmt;
use core::ops::{Deref, DerefMut};

/// `X`, aligned to 64 bytes with `std`.
#[derive(Clone, Copy, PartialEq)]
#[cfg_attr(feature = "std", repr(align(64)))]
pub(crate) struct Aligned<X>(pub(crate) X);

impl<X> Deref for Aligned<X> {
    type Target = X;

    fn deref(&self) -> &X {
        &self.0
    }
}

impl<X> DerefMut for Aligned<X> {
    fn deref_mut(&mut self) -> &mut X {
        &mut self.0
    }
}

impl<X: fmt::Debug> fmt::Debug for Aligned<X> {
    /// As `X`: the alignment is not part of the value.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn starts_on_a_cache_line() {
        let values = [Aligned([0.0_f64; 25]), Aligned([1.0; 25])];
        for value in &values {
            assert_eq!(core::ptr::from_ref(value).addr() % 64, 0);
        }
        assert_eq!(core::mem::align_of::<Aligned<[f64; 25]>>(), 64);
        assert_eq!(format!("{:?}", values[1]), format!("{:?}", [1.0_f64; 25]));
    }
}
