//! The standalone FS-RCA fuzzy system, mirroring `nfcore::fsrca` with runtime (`Dyn`) sizes.

use nalgebra::{DVector, Dyn};
use nfcore::fsrca::{self, OutputGrid};
use numpy::{PyArray1, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::convert::{self, as_array, instance, read_shape, real};
use crate::error::{self, from_core};
use crate::limits::{MAX_GRID_EVALUATIONS, MAX_GRID_POINTS};
use crate::membership::Shape;
use crate::rule_base::GridRuleBase;

type Core = fsrca::FuzzySystem<f64, Dyn, Dyn, Dyn>;

/// A multi-input single-output fuzzy system with two-stage rule credit assignment, FS-RCA (sections 3 and 4.1).
///
/// Parameters
/// ----------
/// rule_base : GridRuleBase
///     The antecedents; rule ``j`` fires with ``A^j(state)``.
/// centres : array_like
///     The consequent centres ``c^j``, shape ``(m,)``.
/// left_spreads : array_like
///     The consequent left spreads ``a_L^j > 0``, shape ``(m,)``.
/// right_spreads : array_like
///     The consequent right spreads ``a_R^j > 0``, shape ``(m,)``.
/// shape : Shape
///     The consequent shape ``L = R`` shared by every rule.
/// stage_one_credits : array_like, optional
///     The stage-I credits ``beta^j > 0`` that reshape the consequents, shape ``(m,)``; default ones.
/// stage_two_credits : array_like, optional
///     The stage-II credits ``omega^j >= 0`` that weigh each rule, shape ``(m,)``; default ones.
///
/// Raises
/// ------
/// DimensionError
///     If a vector is not ``m`` long.
/// DesignError
///     If a spread or ``beta`` is not positive, or an ``omega`` is negative.
/// NonFiniteError
///     If a value is NaN or infinite.
///
/// Notes
/// -----
/// The LMOM implication (15)-(16) and the centre-average defuzzifier (10)::
///
///     c~^j = c^j - beta^j a_LR^j L^-1(A^j),   a_LR = (a_L - a_R) / 2
///     u    = sum_j omega^j A^j c~^j / sum_j omega^j A^j
///
/// Examples
/// --------
/// >>> from neurofuzzy import FuzzySystem, GridRuleBase, LrSet, Shape
/// >>> tri = Shape.type_i(1.0)
/// >>> base = GridRuleBase([0], [[LrSet(0.0, 1.0, 1.0, tri), LrSet(1.0, 1.0, 1.0, tri)]])
/// >>> fs = FuzzySystem(base, [-2.0, 4.0], [1.0, 1.0], [1.0, 1.0], Shape.type_iii(2.0))
/// >>> round(fs.centre_average([0.25]), 12)
/// -0.5
#[pyclass(module = "neurofuzzy", frozen)]
pub struct FuzzySystem(Core);

/// An `m`-vector argument, or `None` for ones.
fn rule_vector(x: Option<&Bound<'_, PyAny>>, name: &str, m: usize) -> PyResult<DVector<f64>> {
    match x {
        Some(x) => Ok(DVector::from_vec(read_shape(x, name, &[m])?)),
        None => Ok(DVector::from_element(m, 1.0)),
    }
}

#[pymethods]
impl FuzzySystem {
    #[new]
    #[pyo3(signature = (
        rule_base, centres, left_spreads, right_spreads, shape, stage_one_credits = None, stage_two_credits = None
    ))]
    fn new(
        rule_base: &Bound<'_, PyAny>,
        centres: &Bound<'_, PyAny>,
        left_spreads: &Bound<'_, PyAny>,
        right_spreads: &Bound<'_, PyAny>,
        shape: &Bound<'_, PyAny>,
        stage_one_credits: Option<&Bound<'_, PyAny>>,
        stage_two_credits: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let rule_base = instance::<GridRuleBase>(rule_base, "rule_base")?;
        let shape = instance::<Shape>(shape, "shape")?;
        let m = rule_base.0.rules();
        let vector = |x: &Bound<'_, PyAny>, name: &str| read_shape(x, name, &[m]).map(DVector::from_vec);
        from_core(Core::new(
            rule_base.0,
            vector(centres, "centres")?,
            vector(left_spreads, "left_spreads")?,
            vector(right_spreads, "right_spreads")?,
            shape.0,
            rule_vector(stage_one_credits, "stage_one_credits", m)?,
            rule_vector(stage_two_credits, "stage_two_credits", m)?,
        ))
        .map(Self)
    }

    /// The rule base.
    #[getter]
    fn rule_base(&self) -> GridRuleBase {
        GridRuleBase(self.0.rule_base().clone())
    }

    /// The number of rules ``m``.
    #[getter]
    fn rules(&self) -> usize {
        self.0.rules()
    }

    /// The consequent centres ``c^j``, shape ``(m,)``.
    #[getter]
    fn centres<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.0.centres().as_slice())
    }

    /// The consequent left spreads ``a_L^j``, shape ``(m,)``.
    #[getter]
    fn left_spreads<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.0.left_spreads().as_slice())
    }

    /// The consequent right spreads ``a_R^j``, shape ``(m,)``.
    #[getter]
    fn right_spreads<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.0.right_spreads().as_slice())
    }

    /// The consequent shape.
    #[getter]
    fn shape(&self) -> Shape {
        Shape(self.0.shape())
    }

    /// The stage-I credits ``beta^j``, shape ``(m,)``.
    #[getter]
    fn stage_one_credits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.0.stage_one_credits().as_slice())
    }

    /// The stage-II credits ``omega^j``, shape ``(m,)``.
    #[getter]
    fn stage_two_credits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.0.stage_two_credits().as_slice())
    }

    /// The firing strengths ``A^j(state)``.
    ///
    /// Parameters
    /// ----------
    /// state : array_like
    ///     The crisp input, shape ``(k,)`` with ``k >= rule_base.min_state_len``.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Shape ``(m,)``.
    ///
    /// Raises
    /// ------
    /// DimensionError
    ///     If ``state`` is not 1-D or too short.
    /// NonFiniteError
    ///     If an entry the rule base reads is NaN or infinite.
    fn firing_strengths<'py>(&self, py: Python<'py>, state: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let state = self.state(state)?;
        let mut strengths = vec![0.0; self.0.rules()];
        from_core(self.0.firing_strengths(&state, &mut strengths))?;
        Ok(PyArray1::from_vec(py, strengths))
    }

    /// The LMOM locations ``c~^j`` (15)-(16) of every rule, fired at ``state``.
    ///
    /// Parameters
    /// ----------
    /// state : array_like
    ///     The crisp input, shape ``(k,)``.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Shape ``(m,)``; a rule that does not fire sits at its centre ``c^j``.
    ///
    /// Raises
    /// ------
    /// DimensionError
    ///     If ``state`` is not 1-D or too short.
    /// NonFiniteError
    ///     If an entry the rule base reads is NaN or infinite.
    fn lmom_locations<'py>(&self, py: Python<'py>, state: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let state = self.state(state)?;
        let mut strengths = vec![0.0; self.0.rules()];
        from_core(self.0.firing_strengths(&state, &mut strengths))?;
        let locations = strengths
            .iter()
            .enumerate()
            .map(|(j, &a)| self.0.lmom_location(j, a).unwrap_or(f64::NAN))
            .collect();
        Ok(PyArray1::from_vec(py, locations))
    }

    /// Centre-average defuzzification (10) with the LMOM locations (16): the controller's defuzzifier.
    ///
    /// Parameters
    /// ----------
    /// state : array_like
    ///     The crisp input, shape ``(k,)``.
    ///
    /// Returns
    /// -------
    /// float
    ///
    /// Raises
    /// ------
    /// NoRuleFiredError
    ///     If ``sum_j omega^j A^j = 0``.
    /// DimensionError
    ///     If ``state`` is not 1-D or too short.
    /// NonFiniteError
    ///     If an input entry or the result is NaN or infinite.
    fn centre_average(&self, state: &Bound<'_, PyAny>) -> PyResult<f64> {
        let state = self.state(state)?;
        let mut strengths = vec![0.0; self.0.rules()];
        from_core(self.0.centre_average(&state, &mut strengths))
    }

    /// Centre-of-area defuzzification (9) of the aggregated set ``F(u) = max_j omega^j min(A^j, B~^j(u))``,
    /// by the trapezoid rule on a uniform grid.
    ///
    /// Parameters
    /// ----------
    /// state : array_like
    ///     The crisp input, shape ``(k,)``.
    /// lo : float
    ///     The lower end of the output interval.
    /// hi : float
    ///     The upper end, ``> lo``.
    /// points : int
    ///     Grid points, ``>= 2``, at most ``2**24`` and with ``points * rules <= 2**28``.
    ///
    /// Returns
    /// -------
    /// float
    ///
    /// Raises
    /// ------
    /// NoRuleFiredError
    ///     If no rule fires.
    /// DesignError
    ///     If the grid is invalid or ``F`` vanishes on all of it.
    /// DimensionError
    ///     If ``state`` is not 1-D or too short.
    /// NonFiniteError
    ///     If an input is NaN or infinite.
    fn centre_of_area(
        &self,
        py: Python<'_>,
        state: &Bound<'_, PyAny>,
        lo: &Bound<'_, PyAny>,
        hi: &Bound<'_, PyAny>,
        points: &Bound<'_, PyAny>,
    ) -> PyResult<f64> {
        let state = self.state(state)?;
        let grid = self.grid(lo, hi, points)?;
        let mut strengths = vec![0.0; self.0.rules()];
        from_core(py.detach(|| self.0.centre_of_area(&state, &mut strengths, &grid)))
    }

    /// Max-criterion defuzzification (11): the mean of the grid points where the aggregated set is largest.
    ///
    /// Parameters
    /// ----------
    /// state : array_like
    ///     The crisp input, shape ``(k,)``.
    /// lo : float
    ///     The lower end of the output interval.
    /// hi : float
    ///     The upper end, ``> lo``.
    /// points : int
    ///     Grid points, ``>= 2``, at most ``2**24`` and with ``points * rules <= 2**28``.
    ///
    /// Returns
    /// -------
    /// float
    ///
    /// Raises
    /// ------
    /// NoRuleFiredError
    ///     If no rule fires.
    /// DesignError
    ///     If the grid is invalid or ``F`` vanishes on all of it.
    /// DimensionError
    ///     If ``state`` is not 1-D or too short.
    /// NonFiniteError
    ///     If an input is NaN or infinite.
    fn max_criterion(
        &self,
        py: Python<'_>,
        state: &Bound<'_, PyAny>,
        lo: &Bound<'_, PyAny>,
        hi: &Bound<'_, PyAny>,
        points: &Bound<'_, PyAny>,
    ) -> PyResult<f64> {
        let state = self.state(state)?;
        let grid = self.grid(lo, hi, points)?;
        let mut strengths = vec![0.0; self.0.rules()];
        from_core(py.detach(|| self.0.max_criterion(&state, &mut strengths, &grid)))
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let cls = py.get_type::<Self>().into_any();
        let args = PyTuple::new(
            py,
            [
                self.rule_base().into_pyobject(py)?.into_any(),
                self.centres(py).into_any(),
                self.left_spreads(py).into_any(),
                self.right_spreads(py).into_any(),
                self.shape().into_pyobject(py)?.into_any(),
                self.stage_one_credits(py).into_any(),
                self.stage_two_credits(py).into_any(),
            ],
        )?;
        Ok((cls, args))
    }

    fn __repr__(&self) -> String {
        format!(
            "FuzzySystem(rules={}, shape={})",
            self.0.rules(),
            Shape(self.0.shape()).__repr__()
        )
    }
}

impl FuzzySystem {
    /// The output grid of the grid defuzzifiers, its size bounded so that the call ends in seconds.
    fn grid(
        &self,
        lo: &Bound<'_, PyAny>,
        hi: &Bound<'_, PyAny>,
        points: &Bound<'_, PyAny>,
    ) -> PyResult<OutputGrid<f64>> {
        let most = (MAX_GRID_EVALUATIONS / self.0.rules().max(1)).clamp(2, MAX_GRID_POINTS);
        let points = convert::integer(points, "points", 2, most)?;
        from_core(OutputGrid::new(real(lo, "lo")?, real(hi, "hi")?, points))
    }

    /// A 1-D state as a vector.
    fn state(&self, state: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
        let array = as_array(state, "state")?;
        let needed = self.0.rule_base().min_state_len();
        match *array.shape() {
            [k] if k >= needed => Ok(array.as_array().iter().copied().collect()),
            _ => Err(error::dimension(
                "state",
                array.shape(),
                &format!("(k,) with k >= {needed}"),
            )),
        }
    }
}
