//! The controller's design as an immutable Python object, mirroring `nfcore::Design` with runtime (`Dyn`) sizes:
//! built and validated once, read through properties, compared, pickled and written as plain Python data.

use nalgebra::{DMatrix, DVector, Dyn};
use nfcore::{Bounds, Gains, Projection, Settings, Supervisor, defaults, riccati};
use numpy::PyArrayDyn;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple, PyType};

use crate::convert::{self, choice, flag_or, instance, items, read_any, read_shape, real, real_or, to_array};
use crate::error::{self, from_core};
use crate::limits::{MAX_ORDER, MAX_SUBSYSTEMS};
use crate::membership::Shape;
use crate::riccati::{check_given, check_hurwitz};
use crate::rule_base::GridRuleBase;

pub(crate) type CoreDesign = nfcore::Design<f64, Dyn, Dyn, Dyn, Dyn, Dyn>;

/// The design of an adaptive neuro-fuzzy controller (sections 4-5): everything chosen once, validated once.
///
/// A ``Design`` is immutable; build a :class:`Controller` from it. ``None`` for an optional argument means the
/// core default (the values are in :mod:`neurofuzzy.defaults`).
///
/// Parameters
/// ----------
/// rule_bases : GridRuleBase or sequence of GridRuleBase
///     The x-rule base of every subsystem (one shared) or of each subsystem (``subsystems`` of them, with equal
///     rule counts). Each reads the state ``x = (y_1, y_1', ..., y_1^(p-1), y_2, ...)``.
/// alpha : array_like
///     Shape ``(subsystems, order)``: row ``i`` is ``alpha_i`` of (24), ``alpha[i, 0]`` multiplying the position
///     error; each row Hurwitz (every root of ``s^p + alpha[i, p-1] s^(p-1) + ... + alpha[i, 0]`` in
///     ``Re s < 0``).
/// q : float or array_like, optional
///     The weight ``Q_i`` of (35): a float (``q I``), a ``(p, p)`` array for every subsystem or ``(n, p, p)``.
///     Default ``defaults.Q_SCALE * I``.
/// rho : float, optional
///     The attenuation level of (35), ``> gamma*``. Default ``defaults.RHO``.
/// riccati : array_like, optional
///     Explicit ``P_i``, shape ``(n, p, p)``, symmetric positive definite. With ``q`` or ``rho`` it must solve
///     (35) for them (relative residual at most 1e-6); alone, it must solve (35) for some ``Q > 0`` and ``rho``
///     (``A_i^T P_i + P_i A_i`` negative definite). Default: solved from ``q`` and ``rho``.
/// shape : Shape, optional
///     The consequent shape whose inverse gives the spread regressor. Default TYPE III with
///     ``b = defaults.SHAPE_EXPONENT``.
/// gain_centres : float or array_like
///     The adaptation gains ``R_i^-1`` of ``theta_c``: a float or shape ``(n,)``, ``> 0``.
/// gain_spreads : float or array_like
///     The gains of ``theta_a``: a float or shape ``(n,)``, ``> 0``.
/// gain_credits : float or array_like
///     The gains of ``omega_ij``: a float or shape ``(n, n)``, ``> 0`` (symmetric in the symmetric variant).
/// bound_centres : float
///     The box ``M`` of (36) on every ``|theta_c|`` component, ``> 0``.
/// bound_spreads : float
///     The bound on every ``|theta_a|`` component, ``> 0``.
/// bound_credits : float
///     The bound on every ``|omega|`` component, ``> 0``.
/// boundary_layer : float, optional
///     The boundary layer ``eps*`` of (37), ``> 0``. Default ``defaults.BOUNDARY_LAYER``.
/// deadzone : float
///     The deadzone size ``d_0 >= 0`` of (36).
/// supervisor : {"spd", "general"}
///     ``"spd"`` keeps the eigenvalues of the symmetric part of ``G^`` at or above ``delta`` (plants with a
///     symmetric positive definite ``G``); ``"general"`` keeps ``G^_ii >= delta_diagonal`` and shrinks the
///     coupling until ``sigma_min(G^) >= delta_singular``.
/// delta : float, optional
///     The eigenvalue floor of ``"spd"``, and the default ``delta_diagonal``. Default ``defaults.DELTA``.
/// delta_diagonal : float, optional
///     The diagonal floor of ``"general"`` (default ``delta``).
/// delta_singular : float, optional
///     The singular-value floor of ``"general"``, ``<= delta_diagonal`` (default ``delta_diagonal``).
/// projection : {"componentwise", "radial"}
///     The projection onto the box ``M``: smooth per component (keeps every bound) or the paper's radial
///     (36)-(37).
/// symmetric : bool
///     The symmetric-G variant (39): one shared rule base, ``omega_ij = omega_ji`` kept exactly.
/// adapt_spreads : bool, optional
///     Whether ``theta_a`` adapts. Default ``defaults.ADAPT_SPREADS``.
///
/// Raises
/// ------
/// DimensionError
///     If an array has the wrong shape (the message names it, with the shape it had and the one it needs), or a
///     size exceeds its ceiling (64 subsystems, order 32).
/// DesignError
///     If a gain, bound or ``delta`` is not positive, a row of ``alpha`` is not Hurwitz (the message gives the
///     root), the deadzone is negative, a setting is unknown, ``riccati`` does not solve (35), the symmetric
///     variant lacks a shared rule base or symmetric gains.
/// InfeasibleDesignError
///     If ``rho`` is at or below ``gamma*`` of some subsystem (the exception carries ``gamma_star``).
/// NonFiniteError
///     If a value is NaN or infinite.
/// TypeError
///     If an argument has the wrong type (the message names it).
///
/// Examples
/// --------
/// >>> from neurofuzzy import Design, GridRuleBase, Membership
/// >>> base = GridRuleBase([0, 1], [[Membership.gaussian(-1.0, 1.0), Membership.gaussian(1.0, 1.0)]] * 2)
/// >>> d = Design(base, [[10.0, 100.0]], gain_centres=50.0, gain_spreads=100.0, gain_credits=1.0,
/// ...            bound_centres=15.0, bound_spreads=6.0, bound_credits=2.0, deadzone=0.0)
/// >>> d.subsystems, d.order, d.rules
/// (1, 2, 4)
/// >>> d.riccati.round(2).tolist()
/// [[[56.78, 0.56], [0.56, 0.06]]]
/// >>> Design.from_dict(d.to_dict()) == d
/// True
#[pyclass(module = "neurofuzzy", frozen, eq)]
#[derive(Clone, Debug, PartialEq)]
pub struct Design(pub(crate) CoreDesign);

/// The arguments of a design, as Python objects (from the constructor or from a mapping).
pub(crate) struct Spec<'a, 'py> {
    pub rule_bases: &'a Bound<'py, PyAny>,
    pub alpha: &'a Bound<'py, PyAny>,
    pub q: Option<&'a Bound<'py, PyAny>>,
    pub rho: Option<&'a Bound<'py, PyAny>>,
    pub riccati: Option<&'a Bound<'py, PyAny>>,
    pub shape: Option<&'a Bound<'py, PyAny>>,
    pub gain_centres: &'a Bound<'py, PyAny>,
    pub gain_spreads: &'a Bound<'py, PyAny>,
    pub gain_credits: &'a Bound<'py, PyAny>,
    pub bound_centres: &'a Bound<'py, PyAny>,
    pub bound_spreads: &'a Bound<'py, PyAny>,
    pub bound_credits: &'a Bound<'py, PyAny>,
    pub boundary_layer: Option<&'a Bound<'py, PyAny>>,
    pub deadzone: &'a Bound<'py, PyAny>,
    pub supervisor: Option<&'a Bound<'py, PyAny>>,
    pub delta: Option<&'a Bound<'py, PyAny>>,
    pub delta_diagonal: Option<&'a Bound<'py, PyAny>>,
    pub delta_singular: Option<&'a Bound<'py, PyAny>>,
    pub projection: Option<&'a Bound<'py, PyAny>>,
    pub symmetric: Option<&'a Bound<'py, PyAny>>,
    pub adapt_spreads: Option<&'a Bound<'py, PyAny>>,
}

/// A matrix from values in C order.
fn row_major(rows: usize, cols: usize, values: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(rows, cols, values)
}

/// One rule base shared by every subsystem, or one per subsystem.
fn rule_bases(x: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<GridRuleBase>> {
    const NEEDED: &str = "a GridRuleBase or a list of GridRuleBase";
    if let Ok(base) = x.cast::<GridRuleBase>() {
        return Ok(vec![base.get().clone(); n]);
    }
    let list = items(x, "rule_bases", NEEDED)?;
    if list.len() != n {
        return Err(error::dimension(
            "rule_bases",
            &[list.len()],
            &format!("({n},) to match alpha"),
        ));
    }
    list.iter()
        .enumerate()
        .map(|(i, base)| instance::<GridRuleBase>(base, &format!("rule_bases[{i}]")))
        .collect()
}

/// The weights `Q_i`: a float (`q I`), one `(p, p)` matrix for all, or `(n, p, p)`.
fn q_matrices(q: Option<&Bound<'_, PyAny>>, n: usize, p: usize) -> PyResult<Vec<DMatrix<f64>>> {
    let Some(q) = q else {
        return Ok(vec![DMatrix::identity(p, p) * defaults::Q_SCALE; n]);
    };
    let (shape, values) = read_any(q, "q")?;
    convert::finite("q", &values)?;
    let weights = q_shaped(&shape, &values, n, p)?;
    for (i, weight) in weights.iter().enumerate() {
        let symmetric = (weight - weight.transpose()).amax() <= 1e-12 * weight.amax();
        if !symmetric || nalgebra::Cholesky::new(weight.clone()).is_none() {
            return Err(error::design(format!(
                "`q` must be symmetric positive definite (a float > 0, or matrices): Q_{i} is not"
            )));
        }
    }
    Ok(weights)
}

/// The weights of [`q_matrices`] by the shape of `q`.
fn q_shaped(shape: &[usize], values: &[f64], n: usize, p: usize) -> PyResult<Vec<DMatrix<f64>>> {
    match *shape {
        [] => Ok(vec![
            DMatrix::identity(p, p)
                * values.first().copied().unwrap_or(f64::NAN);
            n
        ]),
        [a, b] if a == p && b == p => Ok(vec![row_major(p, p, values); n]),
        [k, a, b] if k == n && a == p && b == p => Ok(values.chunks_exact(p * p).map(|c| row_major(p, p, c)).collect()),
        _ => Err(error::dimension(
            "q",
            shape,
            &format!("a float, ({p}, {p}) or ({n}, {p}, {p})"),
        )),
    }
}

impl Design {
    /// Builds and validates a design; the one path of the constructor and of [`Design::from_dict`].
    pub(crate) fn build(py: Python<'_>, spec: &Spec<'_, '_>) -> PyResult<Self> {
        let (alpha_shape, alpha_values) = read_any(spec.alpha, "alpha")?;
        let (n, p) = match *alpha_shape {
            [n, p] if (1..=MAX_SUBSYSTEMS).contains(&n) && (1..=MAX_ORDER).contains(&p) => (n, p),
            _ => {
                return Err(error::dimension(
                    "alpha",
                    &alpha_shape,
                    &format!("(subsystems, order) with 1 <= subsystems <= {MAX_SUBSYSTEMS}, 1 <= order <= {MAX_ORDER}"),
                ));
            }
        };
        convert::finite("alpha", &alpha_values)?;
        for (i, row) in alpha_values.chunks_exact(p).enumerate() {
            check_hurwitz(i, row)?;
        }
        let bases = rule_bases(spec.rule_bases, n)?;
        let m = bases.first().map_or(0, |b| b.0.rules());
        from_core(nfcore::limits::check_controller(n, p, m))?;
        // alpha: row i is α_i, which is column i of nfcore's p×n matrix: the same memory.
        let alpha = DMatrix::from_column_slice(p, n, &alpha_values);
        let companions = (0..n)
            .map(|i| {
                from_core(riccati::companion(&DVector::from_column_slice(
                    alpha.column(i).as_slice(),
                )))
            })
            .collect::<PyResult<Vec<_>>>()?;

        let gains = Gains {
            centres: DVector::from_vec(convert::scalar_or_shape(spec.gain_centres, "gain_centres", &[n])?),
            spreads: DVector::from_vec(convert::scalar_or_shape(spec.gain_spreads, "gain_spreads", &[n])?),
            credits: row_major(
                n,
                n,
                &convert::scalar_or_shape(spec.gain_credits, "gain_credits", &[n, n])?,
            ),
        };
        let delta = real_or(spec.delta, "delta", defaults::DELTA)?;
        let delta_diagonal = spec.delta_diagonal.map(|x| real(x, "delta_diagonal")).transpose()?;
        let delta_singular = spec.delta_singular.map(|x| real(x, "delta_singular")).transpose()?;
        let kind = match spec.supervisor {
            Some(x) => choice(x, "supervisor", &["spd", "general"])?,
            None => "spd",
        };
        let supervisor = if kind == "spd" {
            if delta_diagonal.is_some() || delta_singular.is_some() {
                return Err(error::design(
                    "`delta_diagonal` and `delta_singular` apply only with supervisor=\"general\"".into(),
                ));
            }
            Supervisor::SymmetricPositiveDefinite { delta }
        } else {
            let delta_diagonal = delta_diagonal.unwrap_or(delta);
            Supervisor::General {
                delta_diagonal,
                delta_singular: delta_singular.unwrap_or(delta_diagonal),
            }
        };
        let projection = match spec.projection {
            Some(x) if choice(x, "projection", &["componentwise", "radial"])? == "radial" => Projection::Radial,
            _ => Projection::Componentwise,
        };
        let settings = Settings {
            bounds: Bounds {
                centres: real(spec.bound_centres, "bound_centres")?,
                spreads: real(spec.bound_spreads, "bound_spreads")?,
                credits: real(spec.bound_credits, "bound_credits")?,
                boundary_layer: real_or(spec.boundary_layer, "boundary_layer", defaults::BOUNDARY_LAYER)?,
            },
            deadzone: real(spec.deadzone, "deadzone")?,
            supervisor,
            projection,
            symmetric: flag_or(spec.symmetric, "symmetric", false)?,
            adapt_spreads: flag_or(spec.adapt_spreads, "adapt_spreads", defaults::ADAPT_SPREADS)?,
        };
        let shape = match spec.shape {
            Some(x) => instance::<Shape>(x, "shape")?.0,
            None => nfcore::Shape::TypeIII {
                b: defaults::SHAPE_EXPONENT,
            },
        };
        let rule_bases = DVector::from_iterator(n, bases.into_iter().map(|b| b.0));
        // Everything but P first, with a placeholder P (the identity is symmetric positive definite): a wrong
        // gain or bound is reported before the Riccati design is solved for it.
        let placeholder = DVector::from_element(n, DMatrix::identity(p, p));
        from_core(CoreDesign::new(
            rule_bases.clone(),
            shape,
            alpha.clone(),
            placeholder,
            gains.clone(),
            settings,
        ))?;
        // A given P is checked by the design (symmetric positive definite), then against (35).
        let weighted = spec.q.is_some() || spec.rho.is_some();
        let (riccati_matrices, given) = match spec.riccati {
            Some(given) => {
                let matrices: Vec<DMatrix<f64>> = read_shape(given, "riccati", &[n, p, p])?
                    .chunks_exact(p * p)
                    .map(|c| row_major(p, p, c))
                    .collect();
                let weights = q_matrices(spec.q, n, p)?;
                let rho = real_or(spec.rho, "rho", defaults::RHO)?;
                (matrices, Some((weights, rho)))
            }
            None => {
                let weights = q_matrices(spec.q, n, p)?;
                let rho = real_or(spec.rho, "rho", defaults::RHO)?;
                let b = riccati::input_vector(Dyn(p));
                let solved = from_core(py.detach(|| {
                    companions
                        .iter()
                        .zip(&weights)
                        .map(|(a, weight)| riccati::solve(a, &b, weight, rho).map(|s| s.p))
                        .collect::<nfcore::Result<Vec<_>>>()
                }))?;
                (solved, None)
            }
        };
        let riccati = DVector::from_vec(riccati_matrices);
        let design = from_core(CoreDesign::new(
            rule_bases,
            shape,
            alpha,
            riccati.clone(),
            gains,
            settings,
        ))?;
        if let Some((weights, rho)) = given {
            check_given(
                design.alpha(),
                &companions,
                &riccati,
                weighted.then_some((weights.as_slice(), rho)),
            )?;
        }
        Ok(Self(design))
    }

    fn n(&self) -> usize {
        self.0.subsystems()
    }

    fn p(&self) -> usize {
        self.0.order()
    }
}

#[pymethods]
impl Design {
    #[new]
    #[pyo3(signature = (
        rule_bases, alpha, *, q = None, rho = None, riccati = None, shape = None, gain_centres, gain_spreads,
        gain_credits, bound_centres, bound_spreads, bound_credits, boundary_layer = None, deadzone,
        supervisor = None, delta = None, delta_diagonal = None, delta_singular = None, projection = None,
        symmetric = None, adapt_spreads = None
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        rule_bases: &Bound<'_, PyAny>,
        alpha: &Bound<'_, PyAny>,
        q: Option<&Bound<'_, PyAny>>,
        rho: Option<&Bound<'_, PyAny>>,
        riccati: Option<&Bound<'_, PyAny>>,
        shape: Option<&Bound<'_, PyAny>>,
        gain_centres: &Bound<'_, PyAny>,
        gain_spreads: &Bound<'_, PyAny>,
        gain_credits: &Bound<'_, PyAny>,
        bound_centres: &Bound<'_, PyAny>,
        bound_spreads: &Bound<'_, PyAny>,
        bound_credits: &Bound<'_, PyAny>,
        boundary_layer: Option<&Bound<'_, PyAny>>,
        deadzone: &Bound<'_, PyAny>,
        supervisor: Option<&Bound<'_, PyAny>>,
        delta: Option<&Bound<'_, PyAny>>,
        delta_diagonal: Option<&Bound<'_, PyAny>>,
        delta_singular: Option<&Bound<'_, PyAny>>,
        projection: Option<&Bound<'_, PyAny>>,
        symmetric: Option<&Bound<'_, PyAny>>,
        adapt_spreads: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        Self::build(
            py,
            &Spec {
                rule_bases,
                alpha,
                q,
                rho,
                riccati,
                shape,
                gain_centres,
                gain_spreads,
                gain_credits,
                bound_centres,
                bound_spreads,
                bound_credits,
                boundary_layer,
                deadzone,
                supervisor,
                delta,
                delta_diagonal,
                delta_singular,
                projection,
                symmetric,
                adapt_spreads,
            },
        )
    }

    /// The number of subsystems ``n``.
    #[getter]
    fn subsystems(&self) -> usize {
        self.n()
    }

    /// The order ``p`` (relative degree) of every subsystem.
    #[getter]
    fn order(&self) -> usize {
        self.p()
    }

    /// The number of rules ``m`` of each rule base.
    #[getter]
    fn rules(&self) -> usize {
        self.0.rules()
    }

    /// ``alpha`` of (24), shape ``(n, p)``: row ``i`` is ``alpha_i``.
    #[getter]
    fn alpha<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        to_array(py, &[self.n(), self.p()], self.0.alpha().as_slice().to_vec())
    }

    /// The Riccati solutions ``P_i`` of (35), shape ``(n, p, p)``.
    #[getter]
    fn riccati<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (n, p) = (self.n(), self.p());
        let values = (0..n)
            .filter_map(|i| self.0.riccati(i))
            .flat_map(|m| m.transpose().as_slice().to_vec())
            .collect();
        to_array(py, &[n, p, p], values)
    }

    /// The rule base of each subsystem, a list of ``n`` (equal when shared).
    #[getter]
    fn rule_bases(&self) -> Vec<GridRuleBase> {
        (0..self.n())
            .filter_map(|i| self.0.rule_base(i).cloned().map(GridRuleBase))
            .collect()
    }

    /// The consequent shape.
    #[getter]
    fn shape(&self) -> Shape {
        Shape(self.0.shape())
    }

    /// The adaptation gains: ``centres`` and ``spreads`` of shape ``(n,)``, ``credits`` of shape ``(n, n)``.
    #[getter]
    fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let n = self.n();
        let gains = self.0.gains();
        let dict = PyDict::new(py);
        dict.set_item("centres", to_array(py, &[n], gains.centres.as_slice().to_vec())?)?;
        dict.set_item("spreads", to_array(py, &[n], gains.spreads.as_slice().to_vec())?)?;
        dict.set_item(
            "credits",
            to_array(py, &[n, n], gains.credits.transpose().as_slice().to_vec())?,
        )?;
        Ok(dict)
    }

    /// The box ``M`` and boundary layer: ``centres``, ``spreads``, ``credits`` and ``boundary_layer`` (floats).
    #[getter]
    fn bounds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let b = self.0.settings().bounds;
        let dict = PyDict::new(py);
        dict.set_item("centres", b.centres)?;
        dict.set_item("spreads", b.spreads)?;
        dict.set_item("credits", b.credits)?;
        dict.set_item("boundary_layer", b.boundary_layer)?;
        Ok(dict)
    }

    /// The deadzone size ``d_0`` of (36).
    #[getter]
    fn deadzone(&self) -> f64 {
        self.0.settings().deadzone
    }

    /// The supervisor: ``{"kind": "spd", "delta": ...}`` or ``{"kind": "general", "delta_diagonal": ...,
    /// "delta_singular": ...}``.
    #[getter]
    fn supervisor<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        match self.0.settings().supervisor {
            Supervisor::SymmetricPositiveDefinite { delta } => {
                dict.set_item("kind", "spd")?;
                dict.set_item("delta", delta)?;
            }
            Supervisor::General {
                delta_diagonal,
                delta_singular,
            } => {
                dict.set_item("kind", "general")?;
                dict.set_item("delta_diagonal", delta_diagonal)?;
                dict.set_item("delta_singular", delta_singular)?;
            }
        }
        Ok(dict)
    }

    /// The projection: ``"componentwise"`` or ``"radial"``.
    #[getter]
    fn projection(&self) -> &'static str {
        match self.0.settings().projection {
            Projection::Componentwise => "componentwise",
            Projection::Radial => "radial",
        }
    }

    /// Whether this is the symmetric-G variant (39).
    #[getter]
    fn symmetric(&self) -> bool {
        self.0.settings().symmetric
    }

    /// Whether ``theta_a`` adapts.
    #[getter]
    fn adapt_spreads(&self) -> bool {
        self.0.settings().adapt_spreads
    }

    /// The design as plain Python data (dicts, lists, floats, ints, strings, bools), the layout of the design
    /// file.
    ///
    /// Returns
    /// -------
    /// dict
    ///     Keys ``subsystems``, ``order``, ``shape``, ``alpha``, ``riccati`` (always the solved ``P``),
    ///     ``deadzone``, ``projection``, ``symmetric``, ``adapt_spreads``, ``gains``, ``bounds``, ``supervisor``
    ///     and ``rule_base`` (one entry when shared, else one per subsystem, each with ``inputs`` and
    ///     ``labels``). Floats are the exact stored values.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        dict.set_item("subsystems", self.n())?;
        dict.set_item("order", self.p())?;
        dict.set_item("shape", crate::membership::shape_to_dict(py, self.0.shape())?)?;
        dict.set_item("alpha", self.alpha(py)?.call_method0("tolist")?)?;
        dict.set_item("riccati", self.riccati(py)?.call_method0("tolist")?)?;
        dict.set_item("deadzone", self.deadzone())?;
        dict.set_item("projection", self.projection())?;
        dict.set_item("symmetric", self.symmetric())?;
        dict.set_item("adapt_spreads", self.adapt_spreads())?;
        let gains = self.gains(py)?;
        for (key, value) in gains.clone().iter() {
            gains.set_item(key, value.call_method0("tolist")?)?;
        }
        dict.set_item("gains", gains)?;
        dict.set_item("bounds", self.bounds(py)?)?;
        dict.set_item("supervisor", self.supervisor(py)?)?;
        let bases = self.rule_bases();
        let shown = if self.0.shared_rule_base() {
            &bases[..1]
        } else {
            &bases[..]
        };
        let list = PyList::empty(py);
        for base in shown {
            list.append(base.to_dict(py)?)?;
        }
        dict.set_item("rule_base", list)?;
        Ok(dict)
    }

    /// The design described by ``mapping`` (as :meth:`to_dict` writes it), validated as the constructor does.
    ///
    /// Parameters
    /// ----------
    /// mapping : dict
    ///     The keys of :meth:`to_dict`; ``riccati`` is required and checked to solve (35) for some ``Q > 0``
    ///     and ``rho``.
    ///
    /// Returns
    /// -------
    /// Design
    ///
    /// Raises
    /// ------
    /// DesignError
    ///     If a key is missing or unknown (the message names it), or a value is invalid.
    /// DimensionError
    ///     If ``subsystems`` or ``order`` disagree with ``alpha``, or an array has the wrong shape.
    /// TypeError
    ///     If a value has the wrong type.
    #[classmethod]
    fn from_dict(cls: &Bound<'_, PyType>, mapping: &Bound<'_, PyAny>) -> PyResult<Self> {
        let py = cls.py();
        let top = Keys::new(
            mapping,
            "",
            &[
                "subsystems",
                "order",
                "shape",
                "alpha",
                "riccati",
                "deadzone",
                "projection",
                "symmetric",
                "adapt_spreads",
                "gains",
                "bounds",
                "supervisor",
                "rule_base",
            ],
        )?;
        let gains = Keys::new(&top.get("gains")?, "gains.", &["centres", "spreads", "credits"])?;
        let bounds = Keys::new(
            &top.get("bounds")?,
            "bounds.",
            &["centres", "spreads", "credits", "boundary_layer"],
        )?;
        let supervisor_map = top.get("supervisor")?;
        let kind = choice(
            &Keys::field(&supervisor_map, "supervisor", "kind")?,
            "supervisor.kind",
            &["spd", "general"],
        )?;
        let supervisor = if kind == "spd" {
            Keys::new(&supervisor_map, "supervisor.", &["kind", "delta"])?
        } else {
            Keys::new(
                &supervisor_map,
                "supervisor.",
                &["kind", "delta_diagonal", "delta_singular"],
            )?
        };
        let bases = PyList::empty(py);
        let entries = top.get("rule_base")?;
        for (i, entry) in items(&entries, "rule_base", "a list of rule bases")?.iter().enumerate() {
            bases.append(GridRuleBase::from_dict(entry, &format!("rule_base[{i}]"))?)?;
        }
        let alpha = top.get("alpha")?;
        let rule_bases = if bases.len() == 1 {
            bases.get_item(0)?
        } else {
            bases.into_any()
        };
        let shape = Shape(crate::membership::shape_from_dict(&top.get("shape")?, "shape")?).into_pyobject(py)?;
        let kind = pyo3::types::PyString::new(py, kind).into_any();
        let (delta, delta_diagonal, delta_singular) = if supervisor.has("delta") {
            (Some(supervisor.get("delta")?), None, None)
        } else {
            (
                None,
                Some(supervisor.get("delta_diagonal")?),
                Some(supervisor.get("delta_singular")?),
            )
        };
        let design = Self::build(
            py,
            &Spec {
                rule_bases: &rule_bases,
                alpha: &alpha,
                q: None,
                rho: None,
                riccati: Some(&top.get("riccati")?),
                shape: Some(shape.as_any()),
                gain_centres: &gains.get("centres")?,
                gain_spreads: &gains.get("spreads")?,
                gain_credits: &gains.get("credits")?,
                bound_centres: &bounds.get("centres")?,
                bound_spreads: &bounds.get("spreads")?,
                bound_credits: &bounds.get("credits")?,
                boundary_layer: Some(&bounds.get("boundary_layer")?),
                deadzone: &top.get("deadzone")?,
                supervisor: Some(&kind),
                delta: delta.as_ref(),
                delta_diagonal: delta_diagonal.as_ref(),
                delta_singular: delta_singular.as_ref(),
                projection: Some(&top.get("projection")?),
                symmetric: Some(&top.get("symmetric")?),
                adapt_spreads: Some(&top.get("adapt_spreads")?),
            },
        )?;
        let stated = (top.int("subsystems")?, top.int("order")?);
        if stated != (design.n(), design.p()) {
            return Err(error::dimension(
                "alpha",
                &[design.n(), design.p()],
                &format!("({}, {}) to match `subsystems` and `order`", stated.0, stated.1),
            ));
        }
        Ok(design)
    }

    /// Immutable: a copy is the design itself.
    fn __copy__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    /// Immutable: a deep copy is the design itself.
    fn __deepcopy__(slf: Py<Self>, _memo: &Bound<'_, PyAny>) -> Py<Self> {
        slf
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let rebuild = py.get_type::<Self>().getattr("from_dict")?;
        Ok((rebuild, PyTuple::new(py, [self.to_dict(py)?])?))
    }

    fn __repr__(&self) -> String {
        let s = self.0.settings();
        format!(
            "Design(subsystems={}, order={}, rules={}, projection={:?}, symmetric={}, deadzone={:?})",
            self.n(),
            self.p(),
            self.0.rules(),
            self.projection(),
            if s.symmetric { "True" } else { "False" },
            s.deadzone
        )
    }
}

/// The entries of one table of a design mapping: every key present, no other key.
pub(crate) struct Keys<'py> {
    map: Bound<'py, PyDict>,
    prefix: String,
}

impl<'py> Keys<'py> {
    /// Checks that `x` is a dict with exactly the keys `allowed` (the prefix names the table in messages).
    pub(crate) fn new(x: &Bound<'py, PyAny>, prefix: &str, allowed: &[&str]) -> PyResult<Self> {
        Self::with_optional(x, prefix, allowed, &[])
    }

    /// As [`Keys::new`], with the keys `optional` allowed too but not required.
    pub(crate) fn with_optional(
        x: &Bound<'py, PyAny>,
        prefix: &str,
        required: &[&str],
        optional: &[&str],
    ) -> PyResult<Self> {
        let allowed: Vec<&str> = required.iter().chain(optional).copied().collect();
        let table = if prefix.is_empty() {
            "the design"
        } else {
            prefix.trim_end_matches('.')
        };
        let map = x
            .cast::<PyDict>()
            .map_err(|_| convert::wrong_type(table, "a dict", x))?
            .clone();
        for key in map.keys() {
            let known = key.extract::<String>().ok().filter(|k| allowed.contains(&k.as_str()));
            if known.is_none() {
                return Err(error::design(format!(
                    "`{prefix}{}` is not a key of {table}; allowed: {}",
                    key.str().map_or_else(|_| "?".into(), |s| s.to_string()),
                    allowed.join(", ")
                )));
            }
        }
        for key in required {
            if !map.contains(key)? {
                return Err(error::design(format!("`{prefix}{key}` is missing")));
            }
        }
        Ok(Self {
            map,
            prefix: prefix.into(),
        })
    }

    /// One field of a dict, before its keys are checked (to choose the allowed keys by it).
    fn field(x: &Bound<'py, PyAny>, table: &str, key: &str) -> PyResult<Bound<'py, PyAny>> {
        let map = x
            .cast::<PyDict>()
            .map_err(|_| convert::wrong_type(table, "a dict", x))?;
        map.get_item(key)?
            .ok_or_else(|| error::design(format!("`{table}.{key}` is missing")))
    }

    /// Whether `key` is present.
    pub(crate) fn has(&self, key: &str) -> bool {
        self.map.contains(key).unwrap_or(false)
    }

    /// The value of `key` (present: checked by [`Keys::new`]).
    pub(crate) fn get(&self, key: &str) -> PyResult<Bound<'py, PyAny>> {
        self.map
            .get_item(key)?
            .ok_or_else(|| error::design(format!("`{}{key}` is missing", self.prefix)))
    }

    /// The value of `key` as a float, named by its path.
    pub(crate) fn real(&self, key: &str) -> PyResult<f64> {
        real(&self.get(key)?, &format!("{}{key}", self.prefix))
    }

    /// The value of `key` as a non-negative int, for messages.
    fn int(&self, key: &str) -> PyResult<usize> {
        convert::integer(&self.get(key)?, &format!("{}{key}", self.prefix), 0, usize::MAX)
    }
}
