//! Membership functions: the LR form (12)-(14) of the paper and the robot example's Gaussian and sigmoids.
//!
//! ```text
//! A(s) = L((c − s) / a_L)   for s ≤ c                                  (12), (13)
//!        R((s − c) / a_R)   for s > c,        L = R = one shape of (14):
//!
//! TYPE I    max(0, 1 − |x|^b)        L⁻¹(A) = (1 − A)^(1/b)
//! TYPE II   exp(−|x|^b)              L⁻¹(A) = (−ln A)^(1/b)
//! TYPE III  1 / (1 + |x|^b)          L⁻¹(A) = (1/A − 1)^(1/b)
//! TYPE IV   a3 x³ + a2 x² + a1 x + a0 on |x| ≤ 1, 0 beyond (a0 = 1, non-increasing on [0, 1])
//! ```
//!
//! The inverse shape `L⁻¹` is what the LMOM implication (16) needs to locate an α-cut; TYPE IV inverts by
//! bisection. `b = 1` and `b = 2` take fast paths without `powf`.

use crate::error::{Error, Result, finite, positive};
#[cfg(feature = "std")]
use crate::exp::{LANES, mask, select};
use crate::real::Real;

/// The shape function `L = R` of an LR set, (14).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape<T> {
    /// TYPE I, `max(0, 1 − |x|^b)`: compact support; `b = 1` is the triangle.
    TypeI {
        /// Curvature `b > 0`.
        b: T,
    },
    /// TYPE II, `exp(−|x|^b)`: `b = 2` is the Gaussian.
    TypeII {
        /// Curvature `b > 0`.
        b: T,
    },
    /// TYPE III, `1 / (1 + |x|^b)`: the paper's choice, with `b = 2` in (23).
    TypeIII {
        /// Curvature `b > 0`.
        b: T,
    },
    /// TYPE IV, the cubic `a3 x³ + a2 x² + a1 x + 1` on `|x| ≤ 1` and 0 beyond. The coefficients must make it
    /// non-increasing on `[0, 1]` with `L(1) ≥ 0`; `(2, −3, 0)` is the smoothstep.
    TypeIV {
        /// Cubic coefficient.
        a3: T,
        /// Quadratic coefficient.
        a2: T,
        /// Linear coefficient.
        a1: T,
    },
}

impl<T: Real> Shape<T> {
    /// Checks the parameters: `b > 0` and finite; for TYPE IV finite coefficients, non-increasing on `[0, 1]`
    /// and `L(1) ≥ 0`.
    ///
    /// # Errors
    /// [`Error::NonPositive`] or [`Error::NonFinite`] naming `b`, [`Error::Inconsistent`] for a TYPE IV cubic
    /// that is not a valid shape.
    pub fn validate(&self) -> Result<()> {
        match *self {
            Shape::TypeI { b } | Shape::TypeII { b } | Shape::TypeIII { b } => positive("shape b", b).map(|_| ()),
            Shape::TypeIV { a3, a2, a1 } => {
                finite("shape a3", a3)?;
                finite("shape a2", a2)?;
                finite("shape a1", a1)?;
                let slope = |x: T| T::lit(3.0) * a3 * x * x + T::lit(2.0) * a2 * x + a1;
                // The derivative is a quadratic: its maximum on [0, 1] is at an end or at the vertex.
                let mut max_slope = slope(T::zero()).max(slope(T::one()));
                if a3 != T::zero() {
                    let vertex = -a2 / (T::lit(3.0) * a3);
                    if vertex > T::zero() && vertex < T::one() {
                        max_slope = max_slope.max(slope(vertex));
                    }
                }
                let end = a3 + a2 + a1 + T::one();
                if max_slope > T::lit(1e-12) || end < -T::lit(1e-12) {
                    return Err(Error::Inconsistent(
                        "a TYPE IV shape must be non-increasing on [0, 1] with L(1) = a3 + a2 + a1 + 1 >= 0",
                    ));
                }
                Ok(())
            }
        }
    }

    /// `L(x)` for a normalised distance `x ≥ 0` from the centre (`|x|` is used), in `[0, 1]` for every `x`
    /// including `±∞` (where it is 0). NaN gives NaN; [`Self::try_eval`] rejects it.
    #[inline]
    pub fn eval(&self, x: T) -> T {
        if is_nan(x) {
            return x;
        }
        let x = x.abs();
        match *self {
            Shape::TypeI { b } => (T::one() - pow(x, b)).max(T::zero()),
            Shape::TypeII { b } => (-pow(x, b)).exp(),
            Shape::TypeIII { b } => T::one() / (T::one() + pow(x, b)),
            Shape::TypeIV { a3, a2, a1 } => {
                if x >= T::one() {
                    T::zero()
                } else {
                    (((a3 * x + a2) * x + a1) * x + T::one()).clamp(T::zero(), T::one())
                }
            }
        }
    }

    /// `L⁻¹(A)`: the normalised distance at which the shape falls to the level `A ∈ (0, 1]`, used by LMOM
    /// (16). At `A = 0` it is the edge of the support: 1 for TYPE I and IV, `+∞` for TYPE II and III. A level
    /// outside `[0, 1]` counts as the nearer end; NaN gives NaN ([`Self::try_inverse`] rejects it).
    #[inline]
    pub fn inverse(&self, level: T) -> T {
        if is_nan(level) {
            return level;
        }
        let a = level.clamp(T::zero(), T::one());
        match *self {
            Shape::TypeI { b } => root(T::one() - a, b),
            Shape::TypeII { b } => root(-a.ln(), b),
            Shape::TypeIII { b } => root(T::one() / a - T::one(), b),
            Shape::TypeIV { .. } => {
                // Monotone on [0, 1] by validation: bisection to the type's resolution.
                let (mut lo, mut hi) = (T::zero(), T::one());
                for _ in 0..64 {
                    let mid = (lo + hi) * T::lit(0.5);
                    if self.eval(mid) > a {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                (lo + hi) * T::lit(0.5)
            }
        }
    }

    /// The spread regressor `A · L⁻¹(A)` of docs/design.md §3 in a form that stays finite as `A → 0`.
    ///
    /// ```text
    /// TYPE III:  A (1/A − 1)^(1/b) = A^(1 − 1/b) (1 − A)^(1/b);   b = 2: sqrt(A (1 − A))
    /// ```
    ///
    /// A level outside `[0, 1]` counts as the nearer end; NaN gives NaN ([`Self::try_spread_regressor`] rejects
    /// it). Finite for every level except for TYPE III with `b < 1`, which grows as `A^(1 − 1/b)` when `A → 0`.
    #[inline]
    pub fn spread_regressor(&self, level: T) -> T {
        if is_nan(level) {
            return level;
        }
        let a = level.clamp(T::zero(), T::one());
        if a == T::zero() {
            // The limit A → 0 of A·L⁻¹(A): 0 for every shape with a finite or slowly growing inverse.
            return match *self {
                Shape::TypeIII { b } if b == T::one() => T::one(),
                _ => T::zero(),
            };
        }
        match *self {
            Shape::TypeIII { b } if b == T::lit(2.0) => (a * (T::one() - a)).sqrt(),
            Shape::TypeIII { b } if b == T::one() => T::one() - a,
            Shape::TypeIII { b } => pow(a, T::one() - T::one() / b) * root(T::one() - a, b),
            _ => a * self.inverse(a),
        }
    }
}

impl<T: Real> Shape<T> {
    /// [`Self::eval`] of a number that must not be NaN.
    ///
    /// # Errors
    /// [`Error::NonFinite`] naming `x` for NaN.
    pub fn try_eval(&self, x: T) -> Result<T> {
        not_nan("x", x).map(|x| self.eval(x))
    }

    /// [`Self::inverse`] of a level in `[0, 1]`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for NaN, [`Error::OutOfRange`] for a level outside `[0, 1]`, naming `level`.
    pub fn try_inverse(&self, level: T) -> Result<T> {
        unit_level(level).map(|a| self.inverse(a))
    }

    /// [`Self::spread_regressor`] of a level in `[0, 1]`.
    ///
    /// # Errors
    /// As [`Self::try_inverse`].
    pub fn try_spread_regressor(&self, level: T) -> Result<T> {
        unit_level(level).map(|a| self.spread_regressor(a))
    }

    /// An upper bound on every [`Self::spread_regressor`], where the shape has one of at most 1: the
    /// adaptation's rate bound for θa (the once-per-column box test of (34)).
    ///
    /// ```text
    /// TYPE III, b = 2:   sqrt(A (1 − A)) ≤ 1/2
    /// TYPE III, b ≥ 1:   A^(1 − 1/b) (1 − A)^(1/b) ≤ 1        (both factors ≤ 1)
    /// TYPE I, TYPE IV:   A L⁻¹(A) ≤ 1                          (A ≤ 1 and L⁻¹(A) ≤ 1)
    /// TYPE II, b ≥ 1:    A (−ln A)^(1/b) ≤ (1/(b e))^(1/b) < 1
    /// ```
    ///
    /// `None` for TYPE II and III with `b < 1`, whose regressor grows without bound or past 1 as `b → 0`. The
    /// computed values keep each bound up to a few roundings, which the box test's margin covers.
    pub fn spread_regressor_bound(&self) -> Option<T> {
        match *self {
            Shape::TypeIII { b } if b == T::lit(2.0) => Some(T::lit(0.5)),
            Shape::TypeIII { b } | Shape::TypeII { b } if b >= T::one() => Some(T::one()),
            Shape::TypeI { .. } | Shape::TypeIV { .. } => Some(T::one()),
            _ => None,
        }
    }

    /// [`Self::spread_regressor`] of every level into `out`, with the shape's case chosen once, so that the
    /// paper's TYPE III, b = 2 runs as one loop of square roots without branches.
    #[cfg_attr(feature = "std", inline(always))] // Into the dispatched step (see `controller::measured_step`).
    #[cfg_attr(not(feature = "std"), inline)]
    pub(crate) fn spread_regressors(&self, levels: &[T], out: &mut [T]) {
        match *self {
            Shape::TypeIII { b } if b == T::lit(2.0) => type_iii_b2_regressors(levels, out),
            _ => {
                for (out, &level) in out.iter_mut().zip(levels) {
                    *out = self.spread_regressor(level);
                }
            }
        }
    }
}

/// The spread regressors of TYPE III, b = 2, as one loop of square roots without branches; with `std` compiled
/// for the CPU found at run time (square roots are correctly rounded on every path, so the bits are the same).
#[cfg_attr(
    feature = "std",
    multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx512f+avx512vl"))
)]
#[inline(always)] // The dispatcher, into the step's copy (see `controller::measured_step`).
fn type_iii_b2_regressors<T: Real>(levels: &[T], out: &mut [T]) {
    for (out, &level) in out.iter_mut().zip(levels) {
        // The scalar form's clamp to [0, 1] and its A = 0 case fold into the root of A (1 − A) or 0: for A ≤ 0
        // and A ≥ 1 (±∞ included) A (1 − A) ≤ 0 and the regressor is 0 either way, at A = 0 the root is 0, and
        // NaN stays NaN. The same value as the scalar form for every level.
        *out = regressor_sqrt(level * (T::one() - level));
    }
}

/// `sqrt(max(x, 0))` for the spread regressors s_i of (25) (+0 for `x ≤ 0`, NaN for NaN): the scalar's own square
/// root with `std` (a hardware instruction on the hosts, and a select that vectorises), and on `no_std` targets
/// with a hard-float ABI (an FPU: the Cortex-M4F) in `f32` [`root_f32`], with the FPU's division, instead of
/// `libm`'s integer algorithm (about 50 instructions a call on a Cortex-M4F, whose `vsqrt.f32` a `no_std` build
/// without `unsafe` cannot reach). Without an FPU (the Cortex-M3) a division is a library call and `libm` stays.
#[inline(always)]
fn regressor_sqrt<T: Real>(x: T) -> T {
    #[cfg(all(not(feature = "std"), target_abi = "eabihf"))]
    if let Some(&x32) = (&x as &dyn core::any::Any).downcast_ref::<f32>() {
        return T::from_subset(&root_f32(x32));
    }
    (if x <= T::zero() { T::zero() } else { x }).sqrt()
}

/// [`regressor_sqrt`] in `f32` within one unit in the last place: [`newton_steps`] for a normal finite `x > 0`
/// (one integer test of the bits on the usual path), 0 for `x ≤ 0`, and `libm`'s correctly rounded `sqrtf` for
/// subnormals, +∞ and NaN. It gives the correctly rounded root for three inputs in four and is 1 ulp off for the
/// rest (`root_f32_is_within_one_ulp`).
#[cfg_attr(any(feature = "std", not(target_abi = "eabihf")), allow(dead_code))]
#[inline(always)]
fn root_f32(x: f32) -> f32 {
    // Normal, finite and positive: the bits from f32::MIN_POSITIVE to f32::MAX.
    if x.to_bits().wrapping_sub(0x0080_0000) < 0x7f00_0000 {
        newton_steps(x)
    } else if x <= 0.0 {
        0.0
    } else {
        num_traits::Float::sqrt(x)
    }
}

/// The root of a normal finite `x > 0`: the estimate `2^(e/2)` read off the bits (within 3.5 %), then three
/// Newton steps `y ← y + (x/y − y)/2`, each squaring the relative error (3.5e-2, 6e-4, 2e-7, then the rounding
/// of the last step: within 1 ulp).
#[cfg_attr(any(feature = "std", not(target_abi = "eabihf")), allow(dead_code))]
#[inline(always)]
fn newton_steps(x: f32) -> f32 {
    let mut y = f32::from_bits(0x1fbd_1df5 + (x.to_bits() >> 1));
    for _ in 0..3 {
        y += (x / y - y) * 0.5;
    }
    y
}

/// Whether `x` is NaN (the only value not equal to itself), without a float-only method.
#[inline(always)]
fn is_nan<T: Real>(x: T) -> bool {
    x.partial_cmp(&x).is_none()
}

/// `Ok(x)` unless NaN.
fn not_nan<T: Real>(name: &'static str, x: T) -> Result<T> {
    if is_nan(x) { Err(Error::NonFinite(name)) } else { Ok(x) }
}

/// `Ok(level)` for a level in `[0, 1]`.
fn unit_level<T: Real>(level: T) -> Result<T> {
    let level = not_nan("level", level)?;
    if level < T::zero() || level > T::one() {
        return Err(Error::OutOfRange {
            name: "level",
            value: level.to_f64(),
            min: 0.0,
            max: 1.0,
        });
    }
    Ok(level)
}

/// `x^b` for `x ≥ 0`, with the common curvatures done without `powf`.
#[inline(always)]
fn pow<T: Real>(x: T, b: T) -> T {
    if b == T::lit(2.0) {
        x * x
    } else if b == T::one() {
        x
    } else if x == T::zero() {
        T::zero()
    } else {
        x.powf(b)
    }
}

/// `x^(1/b)` for `x ≥ 0`.
#[inline(always)]
fn root<T: Real>(x: T, b: T) -> T {
    let x = x.max(T::zero());
    if b == T::lit(2.0) {
        x.sqrt()
    } else if b == T::one() {
        x
    } else if x == T::zero() {
        T::zero()
    } else {
        x.powf(T::one() / b)
    }
}

/// An LR fuzzy set (12)-(13): centre `c`, left and right spreads, one shape for both sides.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LrSet<T> {
    centre: T,
    left: T,
    right: T,
    shape: Shape<T>,
}

impl<T: Real> LrSet<T> {
    /// A set with centre `centre`, spreads `left` (a_L) and `right` (a_R) and the shape `shape`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a non-finite centre, [`Error::NonPositive`] for a spread `≤ 0`,
    /// [`Error::OutOfRange`] for a spread outside `[4/√MAX, ε √MAX]` of `T` (the range the paper's labels are
    /// computed in, see [`Self::degree`]), and the errors of [`Shape::validate`].
    pub fn new(centre: T, left: T, right: T, shape: Shape<T>) -> Result<Self> {
        finite("centre", centre)?;
        spread("left spread a_L", left)?;
        spread("right spread a_R", right)?;
        shape.validate()?;
        Ok(Self {
            centre,
            left,
            right,
            shape,
        })
    }

    /// A symmetric set, `a_L = a_R = spread`.
    ///
    /// # Errors
    /// As [`LrSet::new`].
    pub fn symmetric(centre: T, spread: T, shape: Shape<T>) -> Result<Self> {
        Self::new(centre, spread, spread, shape)
    }

    /// The centre `c`.
    pub fn centre(&self) -> T {
        self.centre
    }

    /// The left spread `a_L`.
    pub fn left(&self) -> T {
        self.left
    }

    /// The right spread `a_R`.
    pub fn right(&self) -> T {
        self.right
    }

    /// The shape `L = R`.
    pub fn shape(&self) -> Shape<T> {
        self.shape
    }

    /// The degree of membership of `s`, (12).
    #[inline(always)]
    pub fn degree(&self, s: T) -> T {
        // The side's distance and spread chosen first.
        let (distance, spread) = if s <= self.centre {
            (self.centre - s, self.left)
        } else {
            (s - self.centre, self.right)
        };
        match self.shape {
            // The paper's labels (23) without the general shape's dispatch, in one division.
            Shape::TypeIII { b } if b == T::lit(2.0) => type_iii_b2(distance, spread * spread),
            shape => shape.eval(distance / spread),
        }
    }
}

/// A spread of an LR set: positive and in `[4/√MAX, ε √MAX]` of `T` (f64: 2.98e-154 to 2.98e138, f32: 2.17e-19
/// to 2.20e12), where [`type_iii_b2`]'s square of it is a normal number and `a² + d²` overflows only where the
/// degree is below ε².
fn spread<T: Real>(name: &'static str, value: T) -> Result<T> {
    positive(name, value)?;
    let root = T::max_value().unwrap_or_else(T::one).sqrt();
    let (min, max) = (T::lit(4.0) / root, T::default_epsilon() * root);
    if value >= min && value <= max {
        Ok(value)
    } else {
        Err(Error::OutOfRange {
            name,
            value: value.to_f64(),
            min: min.to_f64(),
            max: max.to_f64(),
        })
    }
}

/// TYPE III with `b = 2` of (14), the paper's labels (23), at the distance `d` from the centre of a side of
/// squared spread `a2`: `1/(1 + (d/a)²)` as `a² / (a² + d²)`, one division where the quotient form takes two in a
/// row (within 4 units in the last place of it). `a²` is normal (see [`LrSet::new`]); `d²` may overflow to
/// `+∞` (the degree is 0) and NaN stays NaN.
#[inline(always)]
fn type_iii_b2<T: Real>(d: T, a2: T) -> T {
    a2 / (a2 + d * d)
}

/// Up to [`LANES`] LR labels of TYPE III with `b = 2` (23) in `f64`, lane by lane: centre and the squares of the
/// left and right spreads.
#[cfg(feature = "std")]
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct LrLanes {
    pub(crate) centre: [f64; LANES],
    pub(crate) left2: [f64; LANES],
    pub(crate) right2: [f64; LANES],
}

/// The degrees (12) of `labels` at their inputs' values `s`, the bits of [`LrSet::degree`] for each, without its
/// branches so that the lanes share vector registers: the side's distance is `s − c` (the rounded `c − s` and
/// `s − c` differ only in sign, and it is squared), its squared spread chosen by `s ≤ c` in the bits (a select of
/// two loads would become a load from a selected address, lane by lane). NaN stays NaN, ±∞ give 0.
#[cfg(feature = "std")]
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx512f+avx512vl"))]
#[inline(always)] // The dispatcher, into the step's copy (see `controller::measured_step`).
pub(crate) fn lr_degrees(labels: &LrLanes, s: &[f64; LANES]) -> [f64; LANES] {
    let mut values = [0.0; LANES];
    for (k, value) in values.iter_mut().enumerate() {
        let left = mask(s[k] <= labels.centre[k]);
        let a2 = select(left, labels.left2[k], labels.right2[k]);
        *value = type_iii_b2(s[k] - labels.centre[k], a2);
    }
    values
}

/// A membership function of an antecedent: any LR set, or the Gaussian and sigmoids of the robot example (§7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Membership<T> {
    /// An LR set (12).
    Lr(LrSet<T>),
    /// `exp(−((s − c)/σ)²)`: the robot's NS and PS labels with `σ = 1`.
    Gaussian {
        /// Centre `c`.
        centre: T,
        /// Width `σ > 0`.
        width: T,
    },
    /// `1 / (1 + exp(k (s − c)))`, falling through ½ at `c`: the robot's NB label, `k = 5, c = −1`.
    SigmoidFalling {
        /// Midpoint `c`.
        centre: T,
        /// Steepness `k > 0`.
        slope: T,
    },
    /// `1 / (1 + exp(−k (s − c)))`, rising through ½ at `c`: the robot's PB label, `k = 5, c = 1`.
    SigmoidRising {
        /// Midpoint `c`.
        centre: T,
        /// Steepness `k > 0`.
        slope: T,
    },
}

impl<T: Real> Membership<T> {
    /// An LR membership function, validated as in [`LrSet::new`].
    ///
    /// # Errors
    /// As [`LrSet::new`].
    pub fn lr(centre: T, left: T, right: T, shape: Shape<T>) -> Result<Self> {
        LrSet::new(centre, left, right, shape).map(Membership::Lr)
    }

    /// A Gaussian `exp(−((s − c)/σ)²)`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::NonPositive`] naming the parameter.
    pub fn gaussian(centre: T, width: T) -> Result<Self> {
        finite("centre", centre)?;
        positive("width", width)?;
        Ok(Membership::Gaussian { centre, width })
    }

    /// A falling sigmoid `1 / (1 + exp(k (s − c)))`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::NonPositive`] naming the parameter.
    pub fn sigmoid_falling(centre: T, slope: T) -> Result<Self> {
        finite("centre", centre)?;
        positive("slope", slope)?;
        Ok(Membership::SigmoidFalling { centre, slope })
    }

    /// A rising sigmoid `1 / (1 + exp(−k (s − c)))`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::NonPositive`] naming the parameter.
    pub fn sigmoid_rising(centre: T, slope: T) -> Result<Self> {
        finite("centre", centre)?;
        positive("slope", slope)?;
        Ok(Membership::SigmoidRising { centre, slope })
    }

    /// [`Self::degree`] of an input that must not be NaN.
    ///
    /// # Errors
    /// [`Error::NonFinite`] naming `s` for NaN.
    pub fn try_degree(&self, s: T) -> Result<T> {
        not_nan("s", s).map(|s| self.degree(s))
    }

    /// Re-checks the parameters of a value built directly from the enum's fields.
    ///
    /// # Errors
    /// As the constructors.
    pub fn validate(&self) -> Result<()> {
        match *self {
            Membership::Lr(set) => LrSet::new(set.centre, set.left, set.right, set.shape).map(|_| ()),
            Membership::Gaussian { centre, width } => Self::gaussian(centre, width).map(|_| ()),
            Membership::SigmoidFalling { centre, slope } => Self::sigmoid_falling(centre, slope).map(|_| ()),
            Membership::SigmoidRising { centre, slope } => Self::sigmoid_rising(centre, slope).map(|_| ()),
        }
    }

    /// The degree of membership of `s`, in `[0, 1]` for every `s` including `±∞` (the limits); NaN gives NaN,
    /// [`Self::try_degree`] rejects it.
    ///
    /// ```
    /// # use nfcore::Membership;
    /// let ps = Membership::gaussian(0.6, 1.0)?;
    /// assert_eq!(ps.degree(1e300), 0.0);
    /// assert!(ps.degree(f64::NAN).is_nan());
    /// assert!(ps.try_degree(f64::NAN).is_err());
    /// # Ok::<(), nfcore::Error>(())
    /// ```
    #[inline(always)]
    pub fn degree(&self, s: T) -> T {
        // The paper's and every LR label first, read in place.
        if let Membership::Lr(set) = self {
            return set.degree(s);
        }
        match *self {
            Membership::Lr(set) => set.degree(s),
            Membership::Gaussian { centre, width } => {
                let z = (s - centre) / width;
                (-z * z).exp()
            }
            Membership::SigmoidFalling { centre, slope } => T::one() / (T::one() + (slope * (s - centre)).exp()),
            Membership::SigmoidRising { centre, slope } => T::one() / (T::one() + (-slope * (s - centre)).exp()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SHAPES: [Shape<f64>; 4] = [
        Shape::TypeI { b: 1.5 },
        Shape::TypeII { b: 2.0 },
        Shape::TypeIII { b: 2.0 },
        Shape::TypeIII { b: 3.0 },
    ];

    #[test]
    fn inverse_undoes_the_shape() {
        for shape in SHAPES.iter().chain(
            [Shape::TypeIV {
                a3: 2.0,
                a2: -3.0,
                a1: 0.0,
            }]
            .iter(),
        ) {
            for k in 1..100 {
                let x = f64::from(k) / 100.0;
                let level = shape.eval(x);
                if level > 0.0 && level < 1.0 {
                    assert!((shape.inverse(level) - x).abs() < 1e-9, "{shape:?} at {x}");
                }
            }
        }
    }

    #[test]
    fn spread_regressor_is_level_times_inverse() {
        for shape in SHAPES {
            for k in 1..100 {
                let a = f64::from(k) / 100.0;
                let direct = a * shape.inverse(a);
                assert!((shape.spread_regressor(a) - direct).abs() < 1e-12, "{shape:?} at {a}");
            }
            assert!(shape.spread_regressor(0.0).abs() < 1e-300);
        }
    }

    #[test]
    fn spread_regressors_match_the_scalar_form() {
        let shape = Shape::TypeIII { b: 2.0 };
        let mut levels = vec![
            0.0,
            -0.0,
            1.0,
            0.5,
            -0.25,
            1.5,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e-300,
            1e-320,
        ];
        levels.extend((0..=1000).map(|k| f64::from(k) / 1000.0));
        let mut out = vec![0.0; levels.len()];
        shape.spread_regressors(&levels, &mut out);
        for (&level, &s) in levels.iter().zip(&out) {
            assert_eq!(s.to_bits(), shape.spread_regressor(level).to_bits(), "at {level}");
        }
        let mut nan = [0.0];
        shape.spread_regressors(&[f64::NAN], &mut nan);
        assert!(nan[0].is_nan());
    }

    #[test]
    fn spread_regressors_keep_their_bound() {
        let shapes = [
            Shape::TypeI { b: 0.5 },
            Shape::TypeI { b: 3.0 },
            Shape::TypeII { b: 1.0 },
            Shape::TypeII { b: 2.0 },
            Shape::TypeIII { b: 1.0 },
            Shape::TypeIII { b: 2.0 },
            Shape::TypeIII { b: 3.0 },
            Shape::TypeIV {
                a3: 2.0,
                a2: -3.0,
                a1: 0.0,
            },
        ];
        for shape in shapes {
            let bound = shape.spread_regressor_bound().unwrap();
            for k in 0..=10_000 {
                let s = shape.spread_regressor(f64::from(k) / 10_000.0);
                assert!(s <= bound, "{shape:?} at {k}: {s} > {bound}");
            }
        }
        assert_eq!(Shape::TypeIII { b: 0.5 }.spread_regressor_bound(), None);
        assert_eq!(Shape::TypeII { b: 0.5 }.spread_regressor_bound(), None);
        // The paper's shape at its peak A = 1/2, in both precisions.
        assert_eq!(Shape::TypeIII { b: 2.0 }.spread_regressor(0.5), 0.5);
        assert_eq!(Shape::TypeIII { b: 2.0_f32 }.spread_regressor(0.5), 0.5);
    }

    #[test]
    fn root_f32_is_within_one_ulp() {
        // Every 997th f32 from the smallest normal number up to 4, plus the ends, against the correctly rounded
        // root. Every normal f32 was checked once the same way: at most 1 ulp, 75.0 % exact.
        let (mut exact, mut total) = (0u32, 0u32);
        let start = f32::MIN_POSITIVE.to_bits();
        let end = 4.0_f32.to_bits();
        for bits in (start..=end)
            .step_by(997)
            .chain([start, end, 0.25_f32.to_bits(), f32::MAX.to_bits()])
        {
            let x = f32::from_bits(bits);
            let (found, expected) = (root_f32(x), x.sqrt());
            let ulps = (i64::from(found.to_bits()) - i64::from(expected.to_bits())).abs();
            assert!(ulps <= 1, "sqrt({x:e}) = {found:e}, expected {expected:e}");
            exact += u32::from(ulps == 0);
            total += 1;
        }
        assert!(f64::from(exact) > 0.7 * f64::from(total), "{exact} of {total} exact");
        // The ends as the std form: 0 for x ≤ 0, the exact root of subnormals and of +∞, NaN for NaN.
        for x in [0.0_f32, -0.0, -1.0, f32::NEG_INFINITY, 1e-40, f32::INFINITY] {
            let expected = if x <= 0.0 { 0.0_f32 } else { x.sqrt() };
            assert_eq!(root_f32(x).to_bits(), expected.to_bits(), "at {x}");
        }
        assert!(root_f32(f32::NAN).is_nan());
    }

    #[test]
    fn lr_set_uses_its_own_spread_on_each_side() {
        let set = LrSet::<f64>::new(1.0, 2.0, 0.5, Shape::TypeIII { b: 2.0 }).unwrap();
        assert!((set.degree(1.0) - 1.0).abs() < 1e-15);
        assert!((set.degree(-1.0) - 0.5).abs() < 1e-15); // (c − s)/a_L = 1
        assert!((set.degree(1.5) - 0.5).abs() < 1e-15); // (s − c)/a_R = 1
    }

    /// TYPE III, b = 2 as `a² / (a² + d²)` is the quotient form `1/(1 + (d/a)²)` of (14) within 4 units in the
    /// last place (or both below the smallest normal number), over the whole range of spreads, in f64 and f32
    /// against f64; where `d²` overflows the degree is 0 and the quotient below ε².
    #[test]
    fn type_iii_b2_is_the_quotient_form() {
        fn check<T: Real>(spreads: [T; 2], scale: f64) {
            let epsilon = T::default_epsilon().to_f64();
            let tolerance = 4.0 * epsilon;
            let mut seed = 0x2545_f491_4f6c_dd1d_u64;
            for &spread in &spreads {
                let set = LrSet::symmetric(T::zero(), spread, Shape::TypeIII { b: T::lit(2.0) }).unwrap();
                assert_eq!(set.degree(T::zero()), T::one());
                assert_eq!(set.degree(T::max_value().unwrap()), T::zero());
                for _ in 0..20_000 {
                    seed ^= seed << 13;
                    seed ^= seed >> 7;
                    seed ^= seed << 17;
                    // Distances from 2^-40 to 2^40 spreads, on either side.
                    let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
                    let sign = if seed & 1 == 0 { 1.0 } else { -1.0 };
                    let s = T::lit(sign * spread.to_f64() * (2f64).powf(80.0 * u - 40.0));
                    let z = s.to_f64() / spread.to_f64();
                    let quotient = 1.0 / (1.0 + z * z);
                    let degree = set.degree(s).to_f64();
                    let error = (degree - quotient).abs();
                    let within = if (s * s).is_finite() {
                        error <= tolerance * quotient || (degree < scale && quotient < scale)
                    } else {
                        degree == 0.0 && quotient < epsilon * epsilon
                    };
                    assert!(within, "{set:?} at {s:?}: {degree} against {quotient}");
                }
            }
        }
        let (r64, r32) = (f64::MAX.sqrt(), f32::MAX.sqrt());
        check::<f64>([4.0 / r64, f64::EPSILON * r64], f64::MIN_POSITIVE);
        check::<f64>([0.3, 1.5], f64::MIN_POSITIVE);
        check::<f32>([4.0 / r32, f32::EPSILON * r32], f64::from(f32::MIN_POSITIVE));
        check::<f32>([0.3, 1.5], f64::from(f32::MIN_POSITIVE));
    }

    #[test]
    fn spreads_outside_their_range_name_the_parameter() {
        let shape = Shape::TypeIII { b: 2.0 };
        let root = f64::MAX.sqrt();
        let (min, max) = (4.0 / root, f64::EPSILON * root);
        assert!(LrSet::new(0.0, min, max, shape).is_ok());
        let range = |name, value| Err(Error::OutOfRange { name, value, min, max });
        assert_eq!(LrSet::new(0.0, 1e139, 1.0, shape), range("left spread a_L", 1e139));
        assert_eq!(LrSet::new(0.0, 1.0, 1e-160, shape), range("right spread a_R", 1e-160));
        // The message gives the extremes in exponent form, the ordinary values as written.
        assert_eq!(
            LrSet::new(0.0, 1e139, 1.0, shape).unwrap_err().to_string(),
            format!("`left spread a_L` = 1e139 is outside the allowed range [{min:e}, {max:e}]")
        );
        let message = Error::OutOfRange {
            name: "x",
            value: 2.5,
            min: 0.0,
            max: 1000.0,
        }
        .to_string();
        assert_eq!(message, "`x` = 2.5 is outside the allowed range [0, 1000]");
        assert!(matches!(
            LrSet::<f32>::new(0.0, 1.0, 1e13, Shape::TypeIII { b: 2.0 }),
            Err(Error::OutOfRange {
                name: "right spread a_R",
                ..
            })
        ));
    }

    #[test]
    fn robot_labels_match_section_7() {
        let nb = Membership::sigmoid_falling(-1.0, 5.0).unwrap();
        let ps = Membership::gaussian(0.6, 1.0).unwrap();
        let pb = Membership::sigmoid_rising(1.0, 5.0).unwrap();
        let x: f64 = 0.3;
        assert!((nb.degree(x) - 1.0 / (1.0 + (5.0 * (x + 1.0)).exp())).abs() < 1e-15);
        assert!((ps.degree(x) - (-(x - 0.6).powi(2)).exp()).abs() < 1e-15);
        assert!((pb.degree(x) - 1.0 / (1.0 + (-5.0 * (x - 1.0)).exp())).abs() < 1e-15);
    }

    #[test]
    fn invalid_parameters_name_the_parameter() {
        let shape = Shape::TypeIII { b: 2.0 };
        assert_eq!(
            LrSet::new(0.0, 0.0, 1.0, shape),
            Err(Error::NonPositive("left spread a_L"))
        );
        assert_eq!(
            LrSet::new(0.0, 1.0, -1.0, shape),
            Err(Error::NonPositive("right spread a_R"))
        );
        assert_eq!(LrSet::new(f64::NAN, 1.0, 1.0, shape), Err(Error::NonFinite("centre")));
        assert_eq!(
            LrSet::new(0.0, 1.0, 1.0, Shape::TypeII { b: 0.0 }),
            Err(Error::NonPositive("shape b"))
        );
        assert!(matches!(
            Shape::TypeIV {
                a3: 0.0,
                a2: 0.0,
                a1: 1.0
            }
            .validate(),
            Err(Error::Inconsistent(_))
        ));
        assert_eq!(Membership::gaussian(0.0, -1.0), Err(Error::NonPositive("width")));
        assert_eq!(
            Membership::sigmoid_rising(0.0, f64::INFINITY),
            Err(Error::NonFinite("slope"))
        );
    }
}
