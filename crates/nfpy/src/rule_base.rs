//! Grid rule bases, mirroring `nfcore::rule_base` with runtime (`Dyn`) sizes.

use nalgebra::Dyn;
use nfcore::{membership, rule_base};
use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::convert::{self, as_array, items};
use crate::error::{self, from_core};
use crate::limits::MAX_BATCH_ENTRIES;
use crate::membership::{Membership, label, label_from_dict, label_to_dict};
use pyo3::types::{PyDict, PyList};

type Core = rule_base::GridRuleBase<f64, Dyn, Dyn, Dyn>;

/// A grid rule base: every combination of one label per input is a rule (5), matched with the product T-norm
/// (A4) after a singleton fuzzifier (A2).
///
/// Parameters
/// ----------
/// inputs : sequence of int
///     Input ``k`` reads ``state[inputs[k]]``.
/// labels : sequence of sequence of Membership or LrSet
///     ``labels[k]`` are the labels covering input ``k`` (at least one each).
///
/// Raises
/// ------
/// DimensionError
///     If ``inputs`` and ``labels`` differ in length.
/// DesignError
///     If there is no input, an input has no labels, an index is negative or the grid has more than
///     ``2**16`` rules.
/// TypeError
///     If an index is not an int or a label not a Membership or LrSet (the message names it).
///
/// Notes
/// -----
/// Rule ``j`` combines label ``l_k`` of every input ``k``; the first input's label varies fastest::
///
///     A^j(s) = prod_k A_k^{l_k}(s_k),   j = l_1 + L_1 (l_2 + L_2 (l_3 + ...)),   m = prod_k L_k
///
/// Examples
/// --------
/// >>> from neurofuzzy import GridRuleBase, Membership
/// >>> near = Membership.gaussian(0.0, 1.0)
/// >>> far = Membership.gaussian(2.0, 1.0)
/// >>> base = GridRuleBase([0, 1], [[near, far], [near, far]])
/// >>> base.rules, base.rule_labels(1)
/// (4, (1, 0))
#[pyclass(module = "neurofuzzy", frozen, from_py_object)]
#[derive(Clone, Debug)]
pub struct GridRuleBase(pub(crate) Core);

#[pymethods]
impl GridRuleBase {
    #[new]
    fn new(inputs: &Bound<'_, PyAny>, labels: &Bound<'_, PyAny>) -> PyResult<Self> {
        let inputs = items(inputs, "inputs", "a list of int state indices")?
            .iter()
            .enumerate()
            .map(|(k, index)| convert::integer(index, &format!("inputs[{k}]"), 0, usize::MAX))
            .collect::<PyResult<Vec<usize>>>()?;
        let sets = items(labels, "labels", "a list of lists of Membership")?;
        let lists = sets
            .iter()
            .enumerate()
            .map(|(k, set)| items(set, &format!("labels[{k}]"), "a list of Membership"))
            .collect::<PyResult<Vec<_>>>()?;
        let labels: Vec<Vec<membership::Membership<f64>>> = lists
            .iter()
            .enumerate()
            .map(|(k, set)| {
                set.iter()
                    .enumerate()
                    .map(|(l, x)| label(x, &format!("labels[{k}][{l}]")))
                    .collect()
            })
            .collect::<PyResult<_>>()?;
        Self::checked(&inputs, &labels)
    }

    /// The number of rules ``m``.
    #[getter]
    fn rules(&self) -> usize {
        self.0.rules()
    }

    /// The number of inputs ``K``.
    #[getter]
    fn inputs(&self) -> usize {
        self.0.inputs()
    }

    /// The state index each input reads.
    #[getter]
    fn input_indices(&self) -> Vec<usize> {
        (0..self.0.inputs()).filter_map(|k| self.0.input_index(k)).collect()
    }

    /// The number of labels ``L_k`` of each input.
    #[getter]
    fn label_counts(&self) -> Vec<usize> {
        (0..self.0.inputs()).filter_map(|k| self.0.label_count(k)).collect()
    }

    /// The smallest state length this rule base can read (the largest input index plus one).
    #[getter]
    fn min_state_len(&self) -> usize {
        self.0.min_state_len()
    }

    /// The labels of input ``k``.
    ///
    /// Parameters
    /// ----------
    /// k : int
    ///     The input, ``0 <= k < inputs``.
    ///
    /// Returns
    /// -------
    /// list of Membership
    ///
    /// Raises
    /// ------
    /// IndexError
    ///     If ``k`` is out of range.
    /// TypeError
    ///     If ``k`` is not an int.
    fn labels(&self, k: &Bound<'_, PyAny>) -> PyResult<Vec<Membership>> {
        let k = convert::index_in(k, "k", self.0.inputs())?;
        Ok(self
            .0
            .labels(k)
            .unwrap_or(&[])
            .iter()
            .copied()
            .map(Membership)
            .collect())
    }

    /// The label of every input in rule ``rule``.
    ///
    /// Parameters
    /// ----------
    /// rule : int
    ///     The rule, ``0 <= rule < rules``.
    ///
    /// Returns
    /// -------
    /// tuple of int
    ///     ``labels[k]`` is the label of input ``k``; the inverse of :meth:`rule_index`.
    ///
    /// Raises
    /// ------
    /// IndexError
    ///     If ``rule`` is out of range.
    /// TypeError
    ///     If ``rule`` is not an int.
    fn rule_labels<'py>(&self, py: Python<'py>, rule: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyTuple>> {
        let rule = convert::index_in(rule, "rule", self.0.rules())?;
        let mut labels = vec![0; self.0.inputs()];
        self.0
            .rule_labels(rule, &mut labels)
            .ok_or_else(|| error::index("rule", rule as i64, self.0.rules()))?;
        PyTuple::new(py, labels)
    }

    /// The rule whose input ``k`` has label ``labels[k]``.
    ///
    /// Parameters
    /// ----------
    /// labels : sequence of int
    ///     One label per input, ``0 <= labels[k] < label_counts[k]``.
    ///
    /// Returns
    /// -------
    /// int
    ///     The rule index; the inverse of :meth:`rule_labels`.
    ///
    /// Raises
    /// ------
    /// DimensionError
    ///     If ``labels`` does not have one entry per input.
    /// IndexError
    ///     If a label is out of range.
    fn rule_index(&self, labels: &Bound<'_, PyAny>) -> PyResult<usize> {
        let labels = items(labels, "labels", "a list of int")?;
        if labels.len() != self.0.inputs() {
            return Err(error::dimension(
                "labels",
                &[labels.len()],
                &format!("({},)", self.0.inputs()),
            ));
        }
        let checked = labels
            .iter()
            .enumerate()
            .map(|(k, label)| convert::index_in(label, &format!("labels[{k}]"), self.0.label_count(k).unwrap_or(0)))
            .collect::<PyResult<Vec<usize>>>()?;
        self.0
            .rule_index(&checked)
            .ok_or_else(|| error::index("labels", -1, self.0.rules()))
    }

    /// The firing strengths ``A^j(state)`` of all rules.
    ///
    /// Parameters
    /// ----------
    /// state : array_like
    ///     A state of shape ``(n,)``, or a batch of states of shape ``(N, n)``, with ``n >= min_state_len``;
    ///     finite.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Shape ``(rules,)`` for one state, ``(N, rules)`` for a batch.
    ///
    /// Raises
    /// ------
    /// DimensionError
    ///     If ``state`` is not 1-D or 2-D or its rows are shorter than ``min_state_len``.
    /// NonFiniteError
    ///     If ``state`` holds NaN or infinity.
    fn firing_strengths<'py>(&self, state: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let py = state.py();
        let array = as_array(state, "state")?;
        let shape = array.shape().to_vec();
        let needed = self.0.min_state_len();
        let m = self.0.rules();
        let wrong = || error::dimension("state", &shape, &format!("(n,) or (N, n) with n >= {needed}"));
        let values: Vec<f64> = array.as_array().iter().copied().collect();
        convert::finite("state", &values)?;
        match *shape.as_slice() {
            [n] if n >= needed => {
                let mut strengths = vec![0.0; m];
                from_core(self.0.firing_strengths(&values, &mut strengths))?;
                Ok(PyArray1::from_vec(py, strengths).into_any())
            }
            [batch, n] if n >= needed => {
                if batch.saturating_mul(m) > MAX_BATCH_ENTRIES {
                    return Err(error::dimension(
                        "state",
                        &shape,
                        &format!("(N, n) with N * rules <= {MAX_BATCH_ENTRIES}: split the batch"),
                    ));
                }
                let mut out = Array2::<f64>::zeros((batch, m));
                for (row, mut strengths) in values.chunks_exact(n).zip(out.rows_mut()) {
                    let slice = strengths.as_slice_mut().ok_or_else(wrong)?;
                    from_core(self.0.firing_strengths(row, slice))?;
                }
                Ok(PyArray2::from_owned_array(py, out).into_any())
            }
            _ => Err(wrong()),
        }
    }

    /// The rule base as plain Python data, the ``[[rule_base]]`` table of a design file.
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``inputs`` (list of int) and ``labels`` (one list per input of dicts: ``{"kind": "lr", "centre",
    ///     "left", "right", "shape"}``, ``{"kind": "gaussian", "centre", "width"}``, or ``{"kind":
    ///     "sigmoid_falling" | "sigmoid_rising", "centre", "slope"}``).
    pub(crate) fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        dict.set_item("inputs", self.input_indices())?;
        let labels = PyList::empty(py);
        for k in 0..self.0.inputs() {
            let set = PyList::empty(py);
            for &l in self.0.labels(k).unwrap_or(&[]) {
                set.append(label_to_dict(py, l)?)?;
            }
            labels.append(set)?;
        }
        dict.set_item("labels", labels)?;
        Ok(dict)
    }

    /// The rule base :meth:`to_dict` wrote, validated as the constructor does.
    ///
    /// Parameters
    /// ----------
    /// mapping : dict
    ///     Exactly the keys ``inputs`` and ``labels``.
    ///
    /// Returns
    /// -------
    /// GridRuleBase
    ///
    /// Raises
    /// ------
    /// DesignError
    ///     If a key is missing or unknown (the message names it), or a label is invalid.
    #[classmethod]
    #[pyo3(name = "from_dict")]
    fn from_mapping(_cls: &Bound<'_, pyo3::types::PyType>, mapping: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::from_dict(mapping, "rule_base")
    }

    fn __len__(&self) -> usize {
        self.0.rules()
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let labels: Vec<Vec<Membership>> = (0..self.0.inputs())
            .map(|k| {
                self.0
                    .labels(k)
                    .unwrap_or(&[])
                    .iter()
                    .copied()
                    .map(Membership)
                    .collect()
            })
            .collect();
        let args = (self.input_indices(), labels).into_pyobject(py)?;
        Ok((py.get_type::<Self>().into_any(), args))
    }

    fn __repr__(&self) -> String {
        format!(
            "GridRuleBase(inputs={:?}, label_counts={:?}, rules={})",
            self.input_indices(),
            self.label_counts(),
            self.0.rules()
        )
    }
}

impl GridRuleBase {
    /// A rule base from checked inputs and labels.
    fn checked(inputs: &[usize], labels: &[Vec<membership::Membership<f64>>]) -> PyResult<Self> {
        let views: Vec<&[membership::Membership<f64>]> = labels.iter().map(Vec::as_slice).collect();
        from_core(Core::new(inputs, &views)).map(Self)
    }

    /// The rule base [`GridRuleBase::to_dict`] wrote; `name` is its path in messages.
    pub(crate) fn from_dict(x: &Bound<'_, PyAny>, name: &str) -> PyResult<Self> {
        let keys = crate::design::Keys::new(x, &format!("{name}."), &["inputs", "labels"])?;
        let inputs = items(&keys.get("inputs")?, &format!("{name}.inputs"), "a list of int")?
            .iter()
            .enumerate()
            .map(|(k, index)| convert::integer(index, &format!("{name}.inputs[{k}]"), 0, usize::MAX))
            .collect::<PyResult<Vec<usize>>>()?;
        let sets = items(
            &keys.get("labels")?,
            &format!("{name}.labels"),
            "a list of lists of labels",
        )?;
        let lists = sets
            .iter()
            .enumerate()
            .map(|(k, set)| items(set, &format!("{name}.labels[{k}]"), "a list of labels"))
            .collect::<PyResult<Vec<_>>>()?;
        let labels = lists
            .iter()
            .enumerate()
            .map(|(k, set)| {
                set.iter()
                    .enumerate()
                    .map(|(l, x)| label_from_dict(x, &format!("{name}.labels[{k}][{l}]")))
                    .collect()
            })
            .collect::<PyResult<Vec<Vec<_>>>>()?;
        Self::checked(&inputs, &labels)
    }
}
