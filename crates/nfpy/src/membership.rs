//! Membership functions: `Shape`, `LrSet` and `Membership`, mirroring `nfcore::membership`.

use nfcore::membership;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::convert::{choice, instance, map_real, real, wrong_type};
use crate::design::Keys;
use crate::error::from_core;

/// The shape function ``L = R`` of an LR fuzzy set, equation (14) of the paper.
///
/// Build one with :meth:`type_i`, :meth:`type_ii`, :meth:`type_iii` or :meth:`type_iv`.
///
/// Notes
/// -----
/// With ``x >= 0`` the normalised distance from the centre::
///
///     TYPE I    max(0, 1 - x^b)
///     TYPE II   exp(-x^b)
///     TYPE III  1 / (1 + x^b)
///     TYPE IV   a3 x^3 + a2 x^2 + a1 x + 1 on x <= 1, 0 beyond
///
/// Examples
/// --------
/// >>> from neurofuzzy import Shape
/// >>> Shape.type_iii(2.0).eval(1.0)
/// 0.5
#[pyclass(module = "neurofuzzy", frozen, eq, from_py_object)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shape(pub(crate) membership::Shape<f64>);

#[pymethods]
impl Shape {
    /// TYPE I, ``max(0, 1 - |x|^b)``: compact support; ``b = 1`` is the triangle.
    ///
    /// Parameters
    /// ----------
    /// b : float
    ///     Curvature, finite and ``> 0``.
    ///
    /// Returns
    /// -------
    /// Shape
    ///
    /// Raises
    /// ------
    /// DesignError
    ///     If ``b <= 0``.
    /// NonFiniteError
    ///     If ``b`` is NaN or infinite.
    #[staticmethod]
    fn type_i(b: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::checked(membership::Shape::TypeI { b: real(b, "b")? })
    }

    /// TYPE II, ``exp(-|x|^b)``: ``b = 2`` is the Gaussian.
    ///
    /// Parameters
    /// ----------
    /// b : float
    ///     Curvature, finite and ``> 0``.
    ///
    /// Returns
    /// -------
    /// Shape
    ///
    /// Raises
    /// ------
    /// DesignError
    ///     If ``b <= 0``.
    /// NonFiniteError
    ///     If ``b`` is NaN or infinite.
    #[staticmethod]
    fn type_ii(b: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::checked(membership::Shape::TypeII { b: real(b, "b")? })
    }

    /// TYPE III, ``1 / (1 + |x|^b)``: the paper's choice, with ``b = 2`` in (23).
    ///
    /// Parameters
    /// ----------
    /// b : float
    ///     Curvature, finite and ``> 0``.
    ///
    /// Returns
    /// -------
    /// Shape
    ///
    /// Raises
    /// ------
    /// DesignError
    ///     If ``b <= 0``.
    /// NonFiniteError
    ///     If ``b`` is NaN or infinite.
    #[staticmethod]
    fn type_iii(b: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::checked(membership::Shape::TypeIII { b: real(b, "b")? })
    }

    /// TYPE IV, the cubic ``a3 x^3 + a2 x^2 + a1 x + 1`` on ``|x| <= 1`` and 0 beyond.
    ///
    /// Parameters
    /// ----------
    /// a3, a2, a1 : float
    ///     Coefficients; the cubic must be non-increasing on ``[0, 1]`` with ``L(1) >= 0``. ``(2, -3, 0)`` is the
    ///     smoothstep.
    ///
    /// Returns
    /// -------
    /// Shape
    ///
    /// Raises
    /// ------
    /// DesignError
    ///     If the cubic is not a valid shape.
    /// NonFiniteError
    ///     If a coefficient is NaN or infinite.
    #[staticmethod]
    fn type_iv(a3: &Bound<'_, PyAny>, a2: &Bound<'_, PyAny>, a1: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::checked(membership::Shape::TypeIV {
            a3: real(a3, "a3")?,
            a2: real(a2, "a2")?,
            a1: real(a1, "a1")?,
        })
    }

    /// ``L(x)`` at the normalised distance ``|x|`` from the centre.
    ///
    /// Parameters
    /// ----------
    /// x : float or array_like
    ///     Normalised distance; the sign is ignored.
    ///
    /// Returns
    /// -------
    /// float or numpy.ndarray
    ///     A float for a scalar ``x``, else a float64 array of ``x``'s shape.
    ///
    /// Raises
    /// ------
    /// NonFiniteError
    ///     If ``x`` holds NaN or infinity.
    /// TypeError
    ///     If ``x`` is not numeric.
    fn eval<'py>(&self, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        map_real(x, "x", |x| self.0.eval(x))
    }

    /// The inverse shape ``L^-1(A)``: the normalised distance at which the shape falls to ``A``, used by the
    /// LMOM implication (16).
    ///
    /// Parameters
    /// ----------
    /// level : float or array_like
    ///     The level ``A``, clamped to ``[0, 1]``.
    ///
    /// Returns
    /// -------
    /// float or numpy.ndarray
    ///     At ``A = 0``: 1 for TYPE I and IV, ``inf`` for TYPE II and III.
    ///
    /// Raises
    /// ------
    /// NonFiniteError
    ///     If ``level`` holds NaN or infinity.
    /// TypeError
    ///     If ``level`` is not numeric.
    fn inverse<'py>(&self, level: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        map_real(level, "level", |a| self.0.inverse(a))
    }

    /// The spread regressor ``A L^-1(A)`` of (23) (docs/design.md section 3), finite as ``A -> 0``.
    ///
    /// Parameters
    /// ----------
    /// level : float or array_like
    ///     The firing strength ``A``, clamped to ``[0, 1]``.
    ///
    /// Returns
    /// -------
    /// float or numpy.ndarray
    ///     For TYPE III with ``b = 2``: ``sqrt(A (1 - A))``.
    ///
    /// Raises
    /// ------
    /// NonFiniteError
    ///     If ``level`` holds NaN or infinity.
    /// TypeError
    ///     If ``level`` is not numeric.
    fn spread_regressor<'py>(&self, level: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        map_real(level, "level", |a| self.0.spread_regressor(a))
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let cls = py.get_type::<Self>();
        Ok(match self.0 {
            membership::Shape::TypeI { b } => (cls.getattr("type_i")?, (b,).into_pyobject(py)?),
            membership::Shape::TypeII { b } => (cls.getattr("type_ii")?, (b,).into_pyobject(py)?),
            membership::Shape::TypeIII { b } => (cls.getattr("type_iii")?, (b,).into_pyobject(py)?),
            membership::Shape::TypeIV { a3, a2, a1 } => (cls.getattr("type_iv")?, (a3, a2, a1).into_pyobject(py)?),
        })
    }

    pub(crate) fn __repr__(&self) -> String {
        match self.0 {
            membership::Shape::TypeI { b } => format!("Shape.type_i({b:?})"),
            membership::Shape::TypeII { b } => format!("Shape.type_ii({b:?})"),
            membership::Shape::TypeIII { b } => format!("Shape.type_iii({b:?})"),
            membership::Shape::TypeIV { a3, a2, a1 } => format!("Shape.type_iv({a3:?}, {a2:?}, {a1:?})"),
        }
    }
}

impl Shape {
    fn checked(shape: membership::Shape<f64>) -> PyResult<Self> {
        from_core(shape.validate())?;
        Ok(Self(shape))
    }
}

/// An LR fuzzy set, equations (12)-(13): centre ``c``, left spread ``a_L``, right spread ``a_R`` and one shape
/// for both sides.
///
/// Parameters
/// ----------
/// centre : float
///     The centre ``c``, finite.
/// left : float
///     The left spread ``a_L``, in ``[2.98e-154, 2.98e138]`` (``[4/sqrt(MAX), eps sqrt(MAX)]`` of ``float``).
/// right : float
///     The right spread ``a_R``, in the same range.
/// shape : Shape
///     The shape ``L = R``.
///
/// Raises
/// ------
/// DesignError
///     If a spread is ``<= 0`` or outside its range, or the shape is invalid.
/// NonFiniteError
///     If a parameter is NaN or infinite.
///
/// Notes
/// -----
/// ::
///
///     A(s) = L((c - s) / a_L)  for s <= c,   R((s - c) / a_R)  for s > c
///
/// Examples
/// --------
/// >>> from neurofuzzy import LrSet, Shape
/// >>> LrSet(1.0, 2.0, 0.5, Shape.type_iii(2.0)).degree(-1.0)
/// 0.5
#[pyclass(module = "neurofuzzy", frozen, eq, from_py_object)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LrSet(pub(crate) membership::LrSet<f64>);

#[pymethods]
impl LrSet {
    #[new]
    fn new(
        centre: &Bound<'_, PyAny>,
        left: &Bound<'_, PyAny>,
        right: &Bound<'_, PyAny>,
        shape: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        from_core(membership::LrSet::new(
            real(centre, "centre")?,
            real(left, "left")?,
            real(right, "right")?,
            instance::<Shape>(shape, "shape")?.0,
        ))
        .map(Self)
    }

    /// A symmetric set, ``a_L = a_R = spread``.
    ///
    /// Parameters
    /// ----------
    /// centre : float
    ///     The centre ``c``, finite.
    /// spread : float
    ///     Both spreads, ``> 0``.
    /// shape : Shape
    ///     The shape ``L = R``.
    ///
    /// Returns
    /// -------
    /// LrSet
    ///
    /// Raises
    /// ------
    /// DesignError
    ///     If ``spread <= 0``.
    /// NonFiniteError
    ///     If a parameter is NaN or infinite.
    #[staticmethod]
    fn symmetric(centre: &Bound<'_, PyAny>, spread: &Bound<'_, PyAny>, shape: &Bound<'_, PyAny>) -> PyResult<Self> {
        from_core(membership::LrSet::symmetric(
            real(centre, "centre")?,
            real(spread, "spread")?,
            instance::<Shape>(shape, "shape")?.0,
        ))
        .map(Self)
    }

    /// The centre ``c``.
    #[getter]
    fn centre(&self) -> f64 {
        self.0.centre()
    }

    /// The left spread ``a_L``.
    #[getter]
    fn left(&self) -> f64 {
        self.0.left()
    }

    /// The right spread ``a_R``.
    #[getter]
    fn right(&self) -> f64 {
        self.0.right()
    }

    /// The shape ``L = R``.
    #[getter]
    fn shape(&self) -> Shape {
        Shape(self.0.shape())
    }

    /// The degree of membership of ``s``, equation (12).
    ///
    /// Parameters
    /// ----------
    /// s : float or array_like
    ///     The input value(s).
    ///
    /// Returns
    /// -------
    /// float or numpy.ndarray
    ///     Degrees in ``[0, 1]``: a float for a scalar ``s``, else a float64 array of ``s``'s shape.
    ///
    /// Raises
    /// ------
    /// NonFiniteError
    ///     If ``s`` holds NaN or infinity.
    /// TypeError
    ///     If ``s`` is not numeric.
    fn degree<'py>(&self, s: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        map_real(s, "s", |s| self.0.degree(s))
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let set = &self.0;
        let args = (set.centre(), set.left(), set.right(), Shape(set.shape())).into_pyobject(py)?;
        Ok((py.get_type::<Self>().into_any(), args))
    }

    fn __repr__(&self) -> String {
        format!(
            "LrSet({:?}, {:?}, {:?}, {})",
            self.0.centre(),
            self.0.left(),
            self.0.right(),
            Shape(self.0.shape()).__repr__()
        )
    }
}

/// A membership function of an antecedent: an LR set (12), or the Gaussian and sigmoids of the paper's robot
/// example (section 7).
///
/// Build one with :meth:`lr`, :meth:`from_lr_set`, :meth:`gaussian`, :meth:`sigmoid_falling` or
/// :meth:`sigmoid_rising`.
///
/// Examples
/// --------
/// >>> from neurofuzzy import Membership
/// >>> Membership.gaussian(0.0, 1.0).degree(0.0)
/// 1.0
#[pyclass(module = "neurofuzzy", frozen, eq, from_py_object)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Membership(pub(crate) membership::Membership<f64>);

#[pymethods]
impl Membership {
    /// An LR membership function, equation (12).
    ///
    /// Parameters
    /// ----------
    /// centre : float
    ///     The centre ``c``, finite.
    /// left : float
    ///     The left spread ``a_L > 0``.
    /// right : float
    ///     The right spread ``a_R > 0``.
    /// shape : Shape
    ///     The shape ``L = R``.
    ///
    /// Returns
    /// -------
    /// Membership
    ///
    /// Raises
    /// ------
    /// DesignError
    ///     If a spread is ``<= 0``.
    /// NonFiniteError
    ///     If a parameter is NaN or infinite.
    #[staticmethod]
    fn lr(
        centre: &Bound<'_, PyAny>,
        left: &Bound<'_, PyAny>,
        right: &Bound<'_, PyAny>,
        shape: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        LrSet::new(centre, left, right, shape).map(|set| Self(membership::Membership::Lr(set.0)))
    }

    /// The membership function of an existing LR set.
    ///
    /// Parameters
    /// ----------
    /// set : LrSet
    ///     The set.
    ///
    /// Returns
    /// -------
    /// Membership
    #[staticmethod]
    fn from_lr_set(set: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Self(membership::Membership::Lr(instance::<LrSet>(set, "set")?.0)))
    }

    /// A Gaussian ``exp(-((s - c) / width)^2)``: the robot's NS and PS labels with ``width = 1``.
    ///
    /// Parameters
    /// ----------
    /// centre : float
    ///     The centre ``c``, finite.
    /// width : float
    ///     The width, ``> 0``.
    ///
    /// Returns
    /// -------
    /// Membership
    ///
    /// Raises
    /// ------
    /// DesignError
    ///     If ``width <= 0``.
    /// NonFiniteError
    ///     If a parameter is NaN or infinite.
    #[staticmethod]
    fn gaussian(centre: &Bound<'_, PyAny>, width: &Bound<'_, PyAny>) -> PyResult<Self> {
        from_core(membership::Membership::gaussian(
            real(centre, "centre")?,
            real(width, "width")?,
        ))
        .map(Self)
    }

    /// A falling sigmoid ``1 / (1 + exp(slope (s - c)))``: the robot's NB label, ``slope = 5, c = -1``.
    ///
    /// Parameters
    /// ----------
    /// centre : float
    ///     The midpoint ``c``, finite.
    /// slope : float
    ///     The steepness, ``> 0``.
    ///
    /// Returns
    /// -------
    /// Membership
    ///
    /// Raises
    /// ------
    /// DesignError
    ///     If ``slope <= 0``.
    /// NonFiniteError
    ///     If a parameter is NaN or infinite.
    #[staticmethod]
    fn sigmoid_falling(centre: &Bound<'_, PyAny>, slope: &Bound<'_, PyAny>) -> PyResult<Self> {
        from_core(membership::Membership::sigmoid_falling(
            real(centre, "centre")?,
            real(slope, "slope")?,
        ))
        .map(Self)
    }

    /// A rising sigmoid ``1 / (1 + exp(-slope (s - c)))``: the robot's PB label, ``slope = 5, c = 1``.
    ///
    /// Parameters
    /// ----------
    /// centre : float
    ///     The midpoint ``c``, finite.
    /// slope : float
    ///     The steepness, ``> 0``.
    ///
    /// Returns
    /// -------
    /// Membership
    ///
    /// Raises
    /// ------
    /// DesignError
    ///     If ``slope <= 0``.
    /// NonFiniteError
    ///     If a parameter is NaN or infinite.
    #[staticmethod]
    fn sigmoid_rising(centre: &Bound<'_, PyAny>, slope: &Bound<'_, PyAny>) -> PyResult<Self> {
        from_core(membership::Membership::sigmoid_rising(
            real(centre, "centre")?,
            real(slope, "slope")?,
        ))
        .map(Self)
    }

    /// The degree of membership of ``s``.
    ///
    /// Parameters
    /// ----------
    /// s : float or array_like
    ///     The input value(s).
    ///
    /// Returns
    /// -------
    /// float or numpy.ndarray
    ///     Degrees in ``[0, 1]``: a float for a scalar ``s``, else a float64 array of ``s``'s shape.
    ///
    /// Raises
    /// ------
    /// NonFiniteError
    ///     If ``s`` holds NaN or infinity.
    /// TypeError
    ///     If ``s`` is not numeric.
    fn degree<'py>(&self, s: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        map_real(s, "s", |s| self.0.degree(s))
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let cls = py.get_type::<Self>();
        Ok(match self.0 {
            membership::Membership::Lr(set) => (cls.getattr("from_lr_set")?, (LrSet(set),).into_pyobject(py)?),
            membership::Membership::Gaussian { centre, width } => {
                (cls.getattr("gaussian")?, (centre, width).into_pyobject(py)?)
            }
            membership::Membership::SigmoidFalling { centre, slope } => {
                (cls.getattr("sigmoid_falling")?, (centre, slope).into_pyobject(py)?)
            }
            membership::Membership::SigmoidRising { centre, slope } => {
                (cls.getattr("sigmoid_rising")?, (centre, slope).into_pyobject(py)?)
            }
        })
    }

    fn __repr__(&self) -> String {
        match self.0 {
            membership::Membership::Lr(set) => format!("Membership.from_lr_set({})", LrSet(set).__repr__()),
            membership::Membership::Gaussian { centre, width } => {
                format!("Membership.gaussian({centre:?}, {width:?})")
            }
            membership::Membership::SigmoidFalling { centre, slope } => {
                format!("Membership.sigmoid_falling({centre:?}, {slope:?})")
            }
            membership::Membership::SigmoidRising { centre, slope } => {
                format!("Membership.sigmoid_rising({centre:?}, {slope:?})")
            }
        }
    }
}

/// A label argument: a `Membership` or an `LrSet`, with a `TypeError` naming it otherwise.
pub(crate) fn label(x: &Bound<'_, PyAny>, name: &str) -> PyResult<membership::Membership<f64>> {
    if let Ok(m) = x.cast::<Membership>() {
        return Ok(m.get().0);
    }
    if let Ok(set) = x.cast::<LrSet>() {
        return Ok(membership::Membership::Lr(set.get().0));
    }
    Err(wrong_type(name, "a Membership or an LrSet", x))
}

/// A shape as plain data: `{"kind": "type_iii", "b": 2.0}`, or `a3`, `a2`, `a1` for TYPE IV.
pub(crate) fn shape_to_dict(py: Python<'_>, shape: membership::Shape<f64>) -> PyResult<Bound<'_, PyDict>> {
    let dict = PyDict::new(py);
    match shape {
        membership::Shape::TypeI { b } => dict.set_item("kind", "type_i").and(dict.set_item("b", b))?,
        membership::Shape::TypeII { b } => dict.set_item("kind", "type_ii").and(dict.set_item("b", b))?,
        membership::Shape::TypeIII { b } => dict.set_item("kind", "type_iii").and(dict.set_item("b", b))?,
        membership::Shape::TypeIV { a3, a2, a1 } => {
            dict.set_item("kind", "type_iv")?;
            dict.set_item("a3", a3)?;
            dict.set_item("a2", a2)?;
            dict.set_item("a1", a1)?;
        }
    }
    Ok(dict)
}

/// The shape [`shape_to_dict`] wrote, validated; `name` is its path in messages.
pub(crate) fn shape_from_dict(x: &Bound<'_, PyAny>, name: &str) -> PyResult<membership::Shape<f64>> {
    let table = x.cast::<PyDict>().map_err(|_| wrong_type(name, "a dict", x))?;
    let kind_value = table
        .get_item("kind")?
        .ok_or_else(|| crate::error::design(format!("`{name}.kind` is missing")))?;
    let kind = choice(
        &kind_value,
        &format!("{name}.kind"),
        &["type_i", "type_ii", "type_iii", "type_iv"],
    )?;
    let prefix = format!("{name}.");
    let shape = if kind == "type_iv" {
        let keys = Keys::new(x, &prefix, &["kind", "a3", "a2", "a1"])?;
        membership::Shape::TypeIV {
            a3: keys.real("a3")?,
            a2: keys.real("a2")?,
            a1: keys.real("a1")?,
        }
    } else {
        let b = Keys::new(x, &prefix, &["kind", "b"])?.real("b")?;
        match kind {
            "type_i" => membership::Shape::TypeI { b },
            "type_ii" => membership::Shape::TypeII { b },
            _ => membership::Shape::TypeIII { b },
        }
    };
    from_core(shape.validate())?;
    Ok(shape)
}

/// A label as plain data: `{"kind": "lr", "centre", "left", "right", "shape"}`, `{"kind": "gaussian", "centre",
/// "width"}` or `{"kind": "sigmoid_falling" | "sigmoid_rising", "centre", "slope"}`.
pub(crate) fn label_to_dict(py: Python<'_>, label: membership::Membership<f64>) -> PyResult<Bound<'_, PyDict>> {
    let dict = PyDict::new(py);
    match label {
        membership::Membership::Lr(set) => {
            dict.set_item("kind", "lr")?;
            dict.set_item("centre", set.centre())?;
            dict.set_item("left", set.left())?;
            dict.set_item("right", set.right())?;
            dict.set_item("shape", shape_to_dict(py, set.shape())?)?;
        }
        membership::Membership::Gaussian { centre, width } => {
            dict.set_item("kind", "gaussian")?;
            dict.set_item("centre", centre)?;
            dict.set_item("width", width)?;
        }
        membership::Membership::SigmoidFalling { centre, slope }
        | membership::Membership::SigmoidRising { centre, slope } => {
            let falling = matches!(label, membership::Membership::SigmoidFalling { .. });
            dict.set_item("kind", if falling { "sigmoid_falling" } else { "sigmoid_rising" })?;
            dict.set_item("centre", centre)?;
            dict.set_item("slope", slope)?;
        }
    }
    Ok(dict)
}

/// The label [`label_to_dict`] wrote, validated; `name` is its path in messages.
pub(crate) fn label_from_dict(x: &Bound<'_, PyAny>, name: &str) -> PyResult<membership::Membership<f64>> {
    let table = x.cast::<PyDict>().map_err(|_| wrong_type(name, "a dict", x))?;
    let kind_value = table
        .get_item("kind")?
        .ok_or_else(|| crate::error::design(format!("`{name}.kind` is missing")))?;
    let kinds = ["lr", "gaussian", "sigmoid_falling", "sigmoid_rising"];
    let kind = choice(&kind_value, &format!("{name}.kind"), &kinds)?;
    let prefix = format!("{name}.");
    let label = match kind {
        "lr" => {
            let keys = Keys::new(x, &prefix, &["kind", "centre", "left", "right", "shape"])?;
            let shape = shape_from_dict(&keys.get("shape")?, &format!("{prefix}shape"))?;
            membership::Membership::lr(keys.real("centre")?, keys.real("left")?, keys.real("right")?, shape)
        }
        "gaussian" => {
            let keys = Keys::new(x, &prefix, &["kind", "centre", "width"])?;
            membership::Membership::gaussian(keys.real("centre")?, keys.real("width")?)
        }
        "sigmoid_falling" => {
            let keys = Keys::new(x, &prefix, &["kind", "centre", "slope"])?;
            membership::Membership::sigmoid_falling(keys.real("centre")?, keys.real("slope")?)
        }
        _ => {
            let keys = Keys::new(x, &prefix, &["kind", "centre", "slope"])?;
            membership::Membership::sigmoid_rising(keys.real("centre")?, keys.real("slope")?)
        }
    };
    from_core(label)
}
