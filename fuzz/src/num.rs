//! Fuzzed scalars: mostly moderate values, with the edges of floating point (zero, subnormals, huge, the
//! extremes, infinities, NaN) and raw bit patterns mixed in, so that both valid and hostile values are common.

use arbitrary::{Arbitrary, Result, Unstructured};

/// The values that break arithmetic: signed zeros, subnormals, the largest finite values (of f64 and of f32),
/// values whose square or product overflows, infinities and NaN.
const SPECIAL: [f64; 22] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    f64::MIN_POSITIVE,
    5e-324,
    -5e-324,
    f64::EPSILON,
    f64::MAX,
    f64::MIN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::NAN,
    1e200,
    -1e200,
    1e-200,
    1e154,
    3.4028234663852886e38,
    3.5e38,
    1.2e-38,
    1e-45,
    -1e20,
];

/// One fuzzed scalar. `raw` marks the hostile kinds (special values and raw bit patterns), which
/// [`Num::pos`] passes through unchanged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num {
    /// The value.
    pub value: f64,
    /// Whether it came from the special table or from raw bits.
    pub raw: bool,
}

impl Num {
    /// A moderate value (not hostile), for building inputs in tests.
    pub fn of(value: f64) -> Self {
        Self { value, raw: false }
    }

    /// The value as given.
    pub fn get(self) -> f64 {
        self.value
    }

    /// A value meant to be positive: moderate values become `|v|` (zero becomes 1/16), hostile ones stay as
    /// they are, so constructors still see zeros, negatives, NaN and infinities.
    pub fn pos(self) -> f64 {
        if self.raw {
            self.value
        } else if self.value == 0.0 {
            0.0625
        } else {
            self.value.abs()
        }
    }
}

impl<'a> Arbitrary<'a> for Num {
    fn arbitrary(u: &mut Unstructured<'a>) -> Result<Self> {
        let tag: u8 = u.arbitrary()?;
        let moderate = |value: f64| Num { value, raw: false };
        Ok(match tag % 8 {
            0..=2 => moderate(f64::from(i8::arbitrary(u)?) / 16.0),
            3 => {
                // Log-uniform magnitude over 10^±39.
                let mantissa = 1.0 + f64::from(u16::arbitrary(u)?) / 65536.0;
                let exponent = i32::from(i8::arbitrary(u)?) % 40;
                let sign = if tag & 0x80 == 0 { 1.0 } else { -1.0 };
                moderate(sign * mantissa * 10f64.powi(exponent))
            }
            4 => Num {
                value: SPECIAL[usize::from(u8::arbitrary(u)?) % SPECIAL.len()],
                raw: true,
            },
            5 => Num {
                value: f64::from_bits(u64::arbitrary(u)?),
                raw: true,
            },
            _ => moderate(f64::from(i16::arbitrary(u)?)),
        })
    }

    fn size_hint(_depth: usize) -> (usize, Option<usize>) {
        (1, Some(9))
    }
}

/// Entry `i` of `values`, cycling; 0 for an empty list.
pub fn cycle(values: &[Num], i: usize) -> f64 {
    if values.is_empty() {
        0.0
    } else {
        values[i % values.len()].get()
    }
}

/// [`Num::pos`] of entry `i` of `values`, cycling; `default` for an empty list.
pub fn cycle_pos(values: &[Num], i: usize, default: f64) -> f64 {
    if values.is_empty() {
        default
    } else {
        values[i % values.len()].pos()
    }
}
