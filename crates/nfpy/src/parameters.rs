//! The learned parameters as an immutable Python object, mirroring `nfcore::Parameters` with runtime sizes.

use nalgebra::Dyn;
use numpy::PyArrayDyn;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple, PyType};

use crate::convert::{instance, read_any, read_shape, to_array};
use crate::design::{Design, Keys};
use crate::error::{self, from_core};

pub(crate) type CoreParameters = nfcore::Parameters<f64, Dyn, Dyn>;

/// The learned parameters ``theta_i = (theta_c_i, theta_a_i, omega_i1, ..., omega_in)`` of (34).
///
/// Immutable: :meth:`replace` gives a copy with some blocks changed. Whether they fit a design (its sizes, the
/// box ``M``, the symmetry of (39)) is checked when they reach a :class:`Controller`.
///
/// Parameters
/// ----------
/// theta_c : array_like
///     The location parameters ``omega^j c_u^j``, shape ``(n, m)``: row ``i`` is ``theta_c_i``.
/// theta_a : array_like
///     The spread differences ``a_LR^j``, shape ``(n, m)``.
/// omega : array_like
///     The credits, shape ``(n, n, m)`` with ``omega[i, j] = omega_ij`` (the estimate of ``g_ij``).
///
/// Raises
/// ------
/// DimensionError
///     If the shapes disagree (the message names the array, its shape and the one it needs).
/// NonFiniteError
///     If a value is NaN or infinite.
/// TypeError
///     If an argument is not numeric.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> from neurofuzzy import Parameters
/// >>> theta = Parameters(np.zeros((1, 4)), np.zeros((1, 4)), np.full((1, 1, 4), 0.5))
/// >>> theta.subsystems, theta.rules, theta.omega[0, 0].tolist()
/// (1, 4, [0.5, 0.5, 0.5, 0.5])
/// >>> theta.replace(theta_c=np.ones((1, 4))) == theta
/// False
#[pyclass(module = "neurofuzzy", frozen, eq)]
#[derive(Clone, Debug, PartialEq)]
pub struct Parameters(pub(crate) CoreParameters);

impl Parameters {
    fn n(&self) -> usize {
        self.0.subsystems()
    }

    fn m(&self) -> usize {
        self.0.rules()
    }

    /// Parameters from arrays in C order, their shapes checked against each other.
    pub(crate) fn read(
        theta_c: &Bound<'_, PyAny>,
        theta_a: &Bound<'_, PyAny>,
        omega: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let (shape, tc) = read_any(theta_c, "theta_c")?;
        let (n, m) = match *shape {
            [n, m] if n > 0 && m > 0 => (n, m),
            _ => return Err(error::dimension("theta_c", &shape, "(n, m) with n, m >= 1")),
        };
        from_core(nfcore::limits::check_parameters(n, m))?;
        let ta = read_shape(theta_a, "theta_a", &[n, m])?;
        let om = read_shape(omega, "omega", &[n, n, m])?;
        // Row i of (n, m) in C order is column i of nfcore's m×n matrix; (n, n, m) is its m×n² matrix.
        from_core(CoreParameters::from_slices(n, m, &tc, &ta, &om)).map(Self)
    }

    /// The initial parameters of `design`, the core's [`nfcore::Parameters::initial`].
    pub(crate) fn initial_for(design: &Design) -> Self {
        Self(CoreParameters::initial(&design.0))
    }
}

#[pymethods]
impl Parameters {
    #[new]
    fn new(theta_c: &Bound<'_, PyAny>, theta_a: &Bound<'_, PyAny>, omega: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::read(theta_c, theta_a, omega)
    }

    /// The default initial parameters of ``design``.
    ///
    /// Parameters
    /// ----------
    /// design : Design
    ///     The design whose sizes they take.
    ///
    /// Returns
    /// -------
    /// Parameters
    ///     ``theta_c = theta_a = 0``, ``omega_ii = defaults.INITIAL_CREDIT`` and ``omega_ij = 0`` off the
    ///     diagonal (so the initial estimate is ``G^ = I + diag(omega_ii . a_i)``).
    ///
    /// Raises
    /// ------
    /// TypeError
    ///     If ``design`` is not a Design.
    #[staticmethod]
    fn initial(design: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Self::initial_for(&instance::<Design>(design, "design")?))
    }

    /// The number of subsystems ``n``.
    #[getter]
    fn subsystems(&self) -> usize {
        self.n()
    }

    /// The number of rules ``m``.
    #[getter]
    fn rules(&self) -> usize {
        self.m()
    }

    /// ``theta_c``, a new array of shape ``(n, m)``.
    #[getter]
    fn theta_c<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        to_array(py, &[self.n(), self.m()], self.0.theta_c.as_slice().to_vec())
    }

    /// ``theta_a``, a new array of shape ``(n, m)``.
    #[getter]
    fn theta_a<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        to_array(py, &[self.n(), self.m()], self.0.theta_a.as_slice().to_vec())
    }

    /// ``omega``, a new array of shape ``(n, n, m)`` with ``omega[i, j] = omega_ij``.
    #[getter]
    fn omega<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.n();
        to_array(py, &[n, n, self.m()], self.0.omega.as_slice().to_vec())
    }

    /// A copy with the given blocks replaced.
    ///
    /// Parameters
    /// ----------
    /// theta_c, theta_a : array_like, optional
    ///     Shape ``(n, m)``.
    /// omega : array_like, optional
    ///     Shape ``(n, n, m)``.
    ///
    /// Returns
    /// -------
    /// Parameters
    ///
    /// Raises
    /// ------
    /// DimensionError
    ///     If a block has the wrong shape.
    /// NonFiniteError
    ///     If a value is NaN or infinite.
    #[pyo3(signature = (*, theta_c = None, theta_a = None, omega = None))]
    fn replace(
        &self,
        theta_c: Option<&Bound<'_, PyAny>>,
        theta_a: Option<&Bound<'_, PyAny>>,
        omega: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (n, m) = (self.n(), self.m());
        let mut next = self.0.clone();
        if let Some(v) = theta_c {
            next.theta_c.copy_from_slice(&read_shape(v, "theta_c", &[n, m])?);
        }
        if let Some(v) = theta_a {
            next.theta_a.copy_from_slice(&read_shape(v, "theta_a", &[n, m])?);
        }
        if let Some(v) = omega {
            next.omega.copy_from_slice(&read_shape(v, "omega", &[n, n, m])?);
        }
        for (name, block) in [
            ("theta_c", next.theta_c.as_slice()),
            ("theta_a", next.theta_a.as_slice()),
            ("omega", next.omega.as_slice()),
        ] {
            crate::convert::finite(name, block)?;
        }
        Ok(Self(next))
    }

    /// The parameters as plain Python data: ``theta_c``, ``theta_a`` and ``omega`` as nested lists of floats.
    ///
    /// Returns
    /// -------
    /// dict
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        dict.set_item("theta_c", self.theta_c(py)?.call_method0("tolist")?)?;
        dict.set_item("theta_a", self.theta_a(py)?.call_method0("tolist")?)?;
        dict.set_item("omega", self.omega(py)?.call_method0("tolist")?)?;
        Ok(dict)
    }

    /// The parameters :meth:`to_dict` wrote.
    ///
    /// Parameters
    /// ----------
    /// mapping : dict
    ///     Exactly the keys ``theta_c``, ``theta_a`` and ``omega``.
    ///
    /// Returns
    /// -------
    /// Parameters
    ///
    /// Raises
    /// ------
    /// DesignError
    ///     If a key is missing or unknown.
    /// DimensionError
    ///     If the shapes disagree.
    /// NonFiniteError
    ///     If a value is NaN or infinite.
    #[classmethod]
    fn from_dict(_cls: &Bound<'_, PyType>, mapping: &Bound<'_, PyAny>) -> PyResult<Self> {
        let keys = Keys::new(mapping, "parameters.", &["theta_c", "theta_a", "omega"])?;
        Self::read(&keys.get("theta_c")?, &keys.get("theta_a")?, &keys.get("omega")?)
    }

    fn __copy__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    fn __deepcopy__(slf: Py<Self>, _memo: &Bound<'_, PyAny>) -> Py<Self> {
        slf
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let args = PyTuple::new(
            py,
            [
                self.theta_c(py)?.into_any(),
                self.theta_a(py)?.into_any(),
                self.omega(py)?.into_any(),
            ],
        )?;
        Ok((py.get_type::<Self>().into_any(), args))
    }

    fn __repr__(&self) -> String {
        format!("Parameters(subsystems={}, rules={})", self.n(), self.m())
    }
}
