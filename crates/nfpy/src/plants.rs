//! The paper's plants, mirroring `nfplants`: the inverted pendulum (57) and the two-link robot (58)-(60).

use nalgebra::{Matrix2, SMatrix, SVector};
use nfplants::{Perturb, Plant, Reference, Scaling};
use numpy::{PyArray1, PyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::convert::{read_into, to_array};
use crate::error::{self, from_core};

/// A fixed-size vector argument.
fn vector<const N: usize>(x: &Bound<'_, PyAny>, name: &str) -> PyResult<SVector<f64, N>> {
    let mut out = SVector::<f64, N>::zeros();
    read_into(x, name, |s| s == [N], || format!("({N},)"), out.as_mut_slice())?;
    Ok(out)
}

fn to_py<'py, const N: usize>(py: Python<'py>, v: &SVector<f64, N>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v.as_slice())
}

fn matrix_to_py<'py, const N: usize>(py: Python<'py>, m: &SMatrix<f64, N, N>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    to_array(py, &[N, N], m.transpose().as_slice().to_vec())
}

/// `(n, p+1)`: row `i` is `(y_id, …, y_id^(p))`.
fn reference_rows<'py, R: Reference<f64, U>, const U: usize>(
    py: Python<'py>,
    reference: &R,
    p: usize,
    t: f64,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let mut values = vec![0.0; U * (p + 1)];
    for order in 0..=p {
        for (i, &v) in reference.derivative(order, t).iter().enumerate() {
            if let Some(entry) = values.get_mut(i * (p + 1) + order) {
                *entry = v;
            }
        }
    }
    to_array(py, &[U, p + 1], values)
}

/// The terms of a sum-of-sinusoids reference: per output, `(sine, cosine, frequency)` of each term.
fn terms<const K: usize, const U: usize>(reference: &nfplants::Sinusoids<f64, K, U>) -> Vec<Vec<(f64, f64, f64)>> {
    reference
        .terms
        .iter()
        .map(|sum| {
            sum.iter()
                .filter(|s| *s != &nfplants::Sinusoid::zero())
                .map(|s| (s.sine, s.cosine, s.frequency))
                .collect()
        })
        .collect()
}

/// A finite time argument.
fn time(t: f64) -> PyResult<f64> {
    if t.is_finite() {
        Ok(t)
    } else {
        Err(error::non_finite("t"))
    }
}

/// One checked RK4 step (`nfplants::try_rk4_step`): finite-in, finite-out, named errors.
fn rk4<P: Plant<f64, N, U>, const N: usize, const U: usize>(
    plant: &P,
    t: f64,
    x: &Bound<'_, PyAny>,
    u: &Bound<'_, PyAny>,
    dt: f64,
) -> PyResult<SVector<f64, N>> {
    let mut x = vector::<N>(x, "x")?;
    let u = vector::<U>(u, "u")?;
    from_core(nfplants::try_rk4_step(plant, t, &mut x, &u, dt))?;
    Ok(x)
}

/// A state argument: finite, within ±`nfplants::checks::STATE_MAX`.
fn state<const N: usize>(x: &Bound<'_, PyAny>) -> PyResult<SVector<f64, N>> {
    let x = vector::<N>(x, "x")?;
    from_core(bounded("x", &x, nfplants::checks::STATE_MAX))?;
    Ok(x)
}

/// An input argument: finite, within ±`nfplants::checks::INPUT_MAX`.
fn input<const U: usize>(u: &Bound<'_, PyAny>) -> PyResult<SVector<f64, U>> {
    let u = vector::<U>(u, "u")?;
    from_core(bounded("u", &u, nfplants::checks::INPUT_MAX))?;
    Ok(u)
}

/// `Ok` if every entry of `values` is within ±`max`.
fn bounded<const N: usize>(name: &'static str, values: &SVector<f64, N>, max: f64) -> nfcore::Result<()> {
    for &value in values.iter() {
        if !value.is_finite() {
            return Err(nfcore::Error::NonFinite(name));
        }
        if value.abs() > max {
            return Err(nfcore::Error::OutOfRange {
                name,
                value,
                min: -max,
                max,
            });
        }
    }
    Ok(())
}

/// The scaling factors of a perturbation.
fn scaling(masses: f64, lengths: f64, inertias: f64, friction: f64) -> Scaling<f64> {
    Scaling {
        masses,
        lengths,
        inertias,
        friction,
    }
}

/// The inverted pendulum on a cart of section 7.1, equation (57): ``n = 1``, ``p = 2``, state ``(theta,
/// theta')`` from upright, input the force on the cart.
///
/// Parameters
/// ----------
/// g : float, optional
///     Gravitational acceleration in m/s^2, in ``[0, 1e3]``; default the paper's 9.8.
/// cart_mass : float, optional
///     ``m_c`` in kg, in ``[1e-6, 1e6]``; default 1.
/// pole_mass : float, optional
///     ``m`` in kg, in ``[1e-6, 1e6]``; default 0.1.
/// half_length : float, optional
///     ``l`` in m, in ``[1e-6, 1e6]``; default 0.5.
/// disturbance_amplitude : float, optional
///     The disturbance ``v = amplitude sin t`` in rad/s^2, ``|amplitude| <= 1e6`` (0 disables it); default 0.5.
///
/// Raises
/// ------
/// DesignError
///     If a parameter is outside its range (the ranges keep (57) finite; states must stay within ``1e6`` and
///     inputs within ``1e9`` in magnitude).
/// NonFiniteError
///     If a parameter is NaN or infinite.
///
/// Notes
/// -----
/// ::
///
///     x1' = x2,   x2' = f(x) + g(x) u + v                                          (57)
///     f = (g sin x1 - m l x2^2 cos x1 sin x1 / (m_c + m)) / (l (4/3 - m cos^2 x1 / (m_c + m)))
///     g = (cos x1 / (m_c + m)) / (l (4/3 - m cos^2 x1 / (m_c + m)))
///
/// Examples
/// --------
/// >>> from neurofuzzy import InvertedPendulum
/// >>> plant = InvertedPendulum()
/// >>> plant.states, plant.subsystems, plant.order
/// (2, 1, 2)
/// >>> plant.derivative(0.0, [0.0, 1.0], [0.0]).tolist()
/// [1.0, 0.0]
#[pyclass(module = "neurofuzzy", frozen)]
pub struct InvertedPendulum(nfplants::InvertedPendulum<f64>);

impl InvertedPendulum {
    /// The nfplants pendulum.
    pub(crate) fn plant(&self) -> nfplants::InvertedPendulum<f64> {
        self.0
    }
}

impl TwoLinkRobot {
    /// The nfplants robot.
    pub(crate) fn plant(&self) -> nfplants::TwoLinkRobot<f64> {
        self.plant
    }
}

#[pymethods]
impl InvertedPendulum {
    #[new]
    #[pyo3(signature = (g = None, cart_mass = None, pole_mass = None, half_length = None, disturbance_amplitude = None))]
    fn new(
        g: Option<f64>,
        cart_mass: Option<f64>,
        pole_mass: Option<f64>,
        half_length: Option<f64>,
        disturbance_amplitude: Option<f64>,
    ) -> PyResult<Self> {
        let paper = nfplants::InvertedPendulum::<f64>::default();
        let plant = nfplants::InvertedPendulum {
            g: g.unwrap_or(paper.g),
            cart_mass: cart_mass.unwrap_or(paper.cart_mass),
            pole_mass: pole_mass.unwrap_or(paper.pole_mass),
            half_length: half_length.unwrap_or(paper.half_length),
            disturbance_amplitude: disturbance_amplitude.unwrap_or(paper.disturbance_amplitude),
        };
        from_core(plant.validate())?;
        Ok(Self(plant))
    }

    /// The same pendulum with its masses (``m_c``, ``m``) and half-length ``l`` scaled; (57) has no separate
    /// inertia or friction, so those factors must be 1.
    ///
    /// Parameters
    /// ----------
    /// masses, lengths, inertias, friction : float
    ///     Scaling factors in ``[1e-3, 1e3]``. Default 1.
    ///
    /// Returns
    /// -------
    /// InvertedPendulum
    ///
    /// Raises
    /// ------
    /// DesignError
    ///     If a factor or a scaled parameter is out of range (the message names it).
    #[pyo3(signature = (*, masses = 1.0, lengths = 1.0, inertias = 1.0, friction = 1.0))]
    fn perturbed(&self, masses: f64, lengths: f64, inertias: f64, friction: f64) -> PyResult<Self> {
        Ok(Self(from_core(
            self.0.scaled(&scaling(masses, lengths, inertias, friction)),
        )?))
    }

    /// The same pendulum with ``factor`` times the pole mass ``m``: the payload of a robustness run.
    ///
    /// Parameters
    /// ----------
    /// factor : float
    ///     In ``[1e-3, 1e3]``.
    ///
    /// Returns
    /// -------
    /// InvertedPendulum
    fn with_payload(&self, factor: f64) -> PyResult<Self> {
        Ok(Self(from_core(self.0.with_payload(factor))?))
    }

    /// The number of state entries, 2.
    #[getter]
    fn states(&self) -> usize {
        2
    }

    /// The number of subsystems ``n`` (inputs and outputs), 1.
    #[getter]
    fn subsystems(&self) -> usize {
        1
    }

    /// The order ``p`` (the relative degree) of every subsystem, 2.
    #[getter]
    fn order(&self) -> usize {
        <nfplants::InvertedPendulum<f64> as Plant<f64, 2, 1>>::RELATIVE_DEGREE
    }

    /// Gravitational acceleration ``g``.
    #[getter]
    fn g(&self) -> f64 {
        self.0.g
    }

    /// The cart mass ``m_c``.
    #[getter]
    fn cart_mass(&self) -> f64 {
        self.0.cart_mass
    }

    /// The pole mass ``m``.
    #[getter]
    fn pole_mass(&self) -> f64 {
        self.0.pole_mass
    }

    /// The half-length ``l``.
    #[getter]
    fn half_length(&self) -> f64 {
        self.0.half_length
    }

    /// The amplitude of the disturbance ``v``.
    #[getter]
    fn disturbance_amplitude(&self) -> f64 {
        self.0.disturbance_amplitude
    }

    /// The state derivative of (57), disturbance included.
    ///
    /// Parameters
    /// ----------
    /// t : float
    ///     Time in s.
    /// x : array_like
    ///     The state ``(theta, theta')``, shape ``(2,)``.
    /// u : array_like
    ///     The force, shape ``(1,)``.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Shape ``(2,)``.
    fn derivative<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let dx = self.0.derivative(time(t)?, &state::<2>(x)?, &input::<1>(u)?);
        Ok(to_py(py, &dx))
    }

    /// The drift ``f(x)`` of (1).
    ///
    /// Parameters
    /// ----------
    /// x : array_like
    ///     The state, shape ``(2,)``.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Shape ``(1,)``.
    fn drift<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(to_py(py, &self.0.drift(&state::<2>(x)?)))
    }

    /// The input gain ``G(x)`` of (1).
    ///
    /// Parameters
    /// ----------
    /// x : array_like
    ///     The state, shape ``(2,)``.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Shape ``(1, 1)``.
    fn gain<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        matrix_to_py(py, &self.0.gain(&state::<2>(x)?))
    }

    /// The disturbance ``v(x, t)`` of (1).
    ///
    /// Parameters
    /// ----------
    /// t : float
    ///     Time in s.
    /// x : array_like
    ///     The state, shape ``(2,)``.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Shape ``(1,)``.
    fn disturbance<'py>(&self, py: Python<'py>, t: f64, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(to_py(py, &self.0.disturbance(time(t)?, &state::<2>(x)?)))
    }

    /// One classic RK4 step from ``t`` to ``t + dt`` with ``u`` held.
    ///
    /// Parameters
    /// ----------
    /// t : float
    ///     Time in s.
    /// x : array_like
    ///     The state, shape ``(2,)``.
    /// u : array_like
    ///     The force, shape ``(1,)``.
    /// dt : float
    ///     The step, ``> 0``.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     The new state, shape ``(2,)``.
    fn step<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        dt: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(to_py(py, &rk4(&self.0, t, x, u, dt)?))
    }

    /// The paper's initial state ``(-pi/60, 0)``.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Shape ``(2,)``.
    fn initial_state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        to_py(py, &nfplants::InvertedPendulum::<f64>::initial_state())
    }

    /// The paper's reference ``y_d = pi/15 sin t + pi/30 cos t`` and its derivatives.
    ///
    /// Parameters
    /// ----------
    /// t : float
    ///     Time in s.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Shape ``(1, 3)``: ``(y_d, y_d', y_d'')``.
    fn reference<'py>(&self, py: Python<'py>, t: f64) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        reference_rows(py, &nfplants::InvertedPendulum::<f64>::reference(), 2, time(t)?)
    }

    /// The terms of the paper's reference: for each output, ``(sine, cosine, frequency)`` of each sinusoid
    /// ``sine sin(frequency t) + cosine cos(frequency t)`` summed into it.
    ///
    /// Returns
    /// -------
    /// list of list of tuple of float
    fn reference_terms(&self) -> Vec<Vec<(f64, f64, f64)>> {
        terms(&nfplants::InvertedPendulum::<f64>::reference())
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let p = &self.0;
        let args = PyTuple::new(
            py,
            [p.g, p.cart_mass, p.pole_mass, p.half_length, p.disturbance_amplitude],
        )?;
        Ok((py.get_type::<Self>().into_any(), args))
    }

    fn __repr__(&self) -> String {
        let p = &self.0;
        format!(
            "InvertedPendulum(g={:?}, cart_mass={:?}, pole_mass={:?}, half_length={:?}, disturbance_amplitude={:?})",
            p.g, p.cart_mass, p.pole_mass, p.half_length, p.disturbance_amplitude
        )
    }
}

/// The two-link planar robot of section 7.2, equations (58)-(60): ``n = 2``, ``p = 2``, state ``(q1, q1', q2,
/// q2')``, inputs the joint torques.
///
/// Parameters
/// ----------
/// l1 : float, optional
///     Length of link 1 in m; default the paper's 2.
/// l2 : float, optional
///     Length of link 2 in m; default 1.6.
/// r1 : float, optional
///     Mass radius of link 1 in m; default ``l1 / 2``.
/// r2 : float, optional
///     Mass radius of link 2 in m; default ``l2 / 2``.
/// j1 : float, optional
///     Inertia of joint 1 in kg m^2; default 5.
/// j2 : float, optional
///     Inertia of joint 2 in kg m^2; default 5.
/// m1 : float, optional
///     Mass of link 1 in kg; default 0.5.
/// m2 : float, optional
///     Mass of link 2 with its load in kg; default 6.35.
/// g : float, optional
///     Gravitational acceleration in m/s^2, in ``[0, 1e3]``; default 9.8.
/// friction : bool
///     Whether the friction terms ``k sin q'`` of (59) act.
/// disturbance : bool
///     Whether the ``sin t`` torque disturbance of (59) acts.
/// gravity : bool
///     Whether gravity acts (False is ``g = 0``).
///
/// Raises
/// ------
/// DesignError
///     If a parameter is outside its range: lengths, masses and inertias in ``[1e-6, 1e6]`` (the ranges keep
///     (58)-(59) finite; states must stay within ``1e6`` and inputs within ``1e9`` in magnitude).
/// NonFiniteError
///     If a parameter is NaN or infinite.
///
/// Notes
/// -----
/// ::
///
///     M(q) q'' + h(q, q') + tau_g(q) = u + d(q', t)                                (58)
///     f(x) = -M^-1 (h + tau_g),   G(x) = M^-1,   v(x, t) = M^-1 d
///
/// Examples
/// --------
/// >>> from neurofuzzy import TwoLinkRobot
/// >>> robot = TwoLinkRobot()
/// >>> robot.inertia([0.3, 0.0]).round(3).tolist()
/// [[26.074, 9.144], [9.144, 9.064]]
#[pyclass(module = "neurofuzzy", frozen)]
#[derive(Clone, Copy)]
pub struct TwoLinkRobot {
    plant: nfplants::TwoLinkRobot<f64>,
    /// The constructor's `g` (the plant's is 0 when gravity is off).
    g: f64,
    friction: bool,
    disturbance: bool,
    gravity: bool,
}

#[pymethods]
impl TwoLinkRobot {
    #[new]
    #[pyo3(signature = (
        l1 = None, l2 = None, r1 = None, r2 = None, j1 = None, j2 = None, m1 = None, m2 = None, g = None,
        friction = true, disturbance = true, gravity = true
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        l1: Option<f64>,
        l2: Option<f64>,
        r1: Option<f64>,
        r2: Option<f64>,
        j1: Option<f64>,
        j2: Option<f64>,
        m1: Option<f64>,
        m2: Option<f64>,
        g: Option<f64>,
        friction: bool,
        disturbance: bool,
        gravity: bool,
    ) -> PyResult<Self> {
        let paper = nfplants::TwoLinkRobot::<f64>::default();
        let (l1, l2) = (l1.unwrap_or(paper.l1), l2.unwrap_or(paper.l2));
        let g = g.unwrap_or(paper.g);
        let mut plant = nfplants::TwoLinkRobot {
            l1,
            l2,
            // The paper's mass radii are half the link lengths.
            r1: r1.unwrap_or(0.5 * l1),
            r2: r2.unwrap_or(0.5 * l2),
            j1: j1.unwrap_or(paper.j1),
            j2: j2.unwrap_or(paper.j2),
            m1: m1.unwrap_or(paper.m1),
            m2: m2.unwrap_or(paper.m2),
            g,
            ..paper
        };
        from_core(plant.validate())?;
        if !friction {
            plant = plant.without_friction();
        }
        if !disturbance {
            plant = plant.without_disturbance();
        }
        if !gravity {
            plant = plant.without_gravity();
        }
        Ok(Self {
            plant,
            g,
            friction,
            disturbance,
            gravity,
        })
    }

    /// The same robot with its masses, lengths (and mass radii), inertias and friction coefficients scaled.
    ///
    /// Parameters
    /// ----------
    /// masses, lengths, inertias, friction : float
    ///     Scaling factors in ``[1e-3, 1e3]``. Default 1.
    ///
    /// Returns
    /// -------
    /// TwoLinkRobot
    ///
    /// Raises
    /// ------
    /// DesignError
    ///     If a factor or a scaled parameter is out of range (the message names it).
    #[pyo3(signature = (*, masses = 1.0, lengths = 1.0, inertias = 1.0, friction = 1.0))]
    fn perturbed(&self, masses: f64, lengths: f64, inertias: f64, friction: f64) -> PyResult<Self> {
        let plant = from_core(self.plant.scaled(&scaling(masses, lengths, inertias, friction)))?;
        Ok(Self { plant, ..*self })
    }

    /// The same robot with ``factor`` times the mass ``m2`` of link 2 and its load.
    ///
    /// Parameters
    /// ----------
    /// factor : float
    ///     In ``[1e-3, 1e3]``.
    ///
    /// Returns
    /// -------
    /// TwoLinkRobot
    fn with_payload(&self, factor: f64) -> PyResult<Self> {
        let plant = from_core(self.plant.with_payload(factor))?;
        Ok(Self { plant, ..*self })
    }

    /// The nominal model of section 7.2 (``J1 = 4.8``, ``J2 = 5.1``, ``m1 = 0.48``, ``m2 = 6.30``) used for the
    /// least-squares initial credits.
    ///
    /// Returns
    /// -------
    /// TwoLinkRobot
    #[staticmethod]
    fn nominal() -> Self {
        let plant = nfplants::TwoLinkRobot::<f64>::nominal();
        Self {
            g: plant.g,
            plant,
            friction: true,
            disturbance: true,
            gravity: true,
        }
    }

    /// The number of state entries, 4.
    #[getter]
    fn states(&self) -> usize {
        4
    }

    /// The number of subsystems ``n`` (inputs and outputs), 2.
    #[getter]
    fn subsystems(&self) -> usize {
        2
    }

    /// The order ``p`` (the relative degree) of every subsystem, 2.
    #[getter]
    fn order(&self) -> usize {
        <nfplants::TwoLinkRobot<f64> as Plant<f64, 4, 2>>::RELATIVE_DEGREE
    }

    /// The state derivative of (58)-(59), friction and disturbance included.
    ///
    /// Parameters
    /// ----------
    /// t : float
    ///     Time in s.
    /// x : array_like
    ///     The state ``(q1, q1', q2, q2')``, shape ``(4,)``.
    /// u : array_like
    ///     The torques, shape ``(2,)``.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Shape ``(4,)``.
    fn derivative<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let dx = self.plant.derivative(time(t)?, &state::<4>(x)?, &input::<2>(u)?);
        Ok(to_py(py, &dx))
    }

    /// The drift ``f(x) = -M^-1 (h + tau_g)``.
    ///
    /// Parameters
    /// ----------
    /// x : array_like
    ///     The state, shape ``(4,)``.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Shape ``(2,)``.
    fn drift<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(to_py(py, &self.plant.drift(&state::<4>(x)?)))
    }

    /// The input gain ``G(x) = M(q)^-1``.
    ///
    /// Parameters
    /// ----------
    /// x : array_like
    ///     The state, shape ``(4,)``.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Shape ``(2, 2)``.
    fn gain<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        matrix_to_py(py, &self.plant.gain(&state::<4>(x)?))
    }

    /// The disturbance ``v(x, t) = M^-1 d``: friction and torque disturbance as accelerations.
    ///
    /// Parameters
    /// ----------
    /// t : float
    ///     Time in s.
    /// x : array_like
    ///     The state, shape ``(4,)``.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Shape ``(2,)``.
    fn disturbance<'py>(&self, py: Python<'py>, t: f64, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(to_py(py, &self.plant.disturbance(time(t)?, &state::<4>(x)?)))
    }

    /// One classic RK4 step from ``t`` to ``t + dt`` with ``u`` held.
    ///
    /// Parameters
    /// ----------
    /// t : float
    ///     Time in s.
    /// x : array_like
    ///     The state, shape ``(4,)``.
    /// u : array_like
    ///     The torques, shape ``(2,)``.
    /// dt : float
    ///     The step, ``> 0``.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     The new state, shape ``(4,)``.
    fn step<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        dt: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(to_py(py, &rk4(&self.plant, t, x, u, dt)?))
    }

    /// The paper's initial state ``q = (-1.5, -1.2)``, ``q' = 0``.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Shape ``(4,)``.
    fn initial_state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        to_py(py, &nfplants::TwoLinkRobot::<f64>::initial_state())
    }

    /// The paper's reference (60) and its derivatives.
    ///
    /// Parameters
    /// ----------
    /// t : float
    ///     Time in s.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Shape ``(2, 3)``: row ``i`` is ``(q_id, q_id', q_id'')``.
    fn reference<'py>(&self, py: Python<'py>, t: f64) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        reference_rows(py, &nfplants::TwoLinkRobot::<f64>::reference(), 2, time(t)?)
    }

    /// The terms of the paper's reference: for each output, ``(sine, cosine, frequency)`` of each sinusoid
    /// ``sine sin(frequency t) + cosine cos(frequency t)`` summed into it.
    ///
    /// Returns
    /// -------
    /// list of list of tuple of float
    fn reference_terms(&self) -> Vec<Vec<(f64, f64, f64)>> {
        terms(&nfplants::TwoLinkRobot::<f64>::reference())
    }

    /// The inertia matrix ``M(q)`` of (58).
    ///
    /// Parameters
    /// ----------
    /// q : array_like
    ///     The joint angles, shape ``(2,)``.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Shape ``(2, 2)``, symmetric positive definite.
    fn inertia<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let m: Matrix2<f64> = self.plant.inertia(&vector::<2>(q, "q")?);
        matrix_to_py(py, &m)
    }

    /// The kinetic energy ``1/2 q'^T M(q) q'`` in J.
    ///
    /// Parameters
    /// ----------
    /// x : array_like
    ///     The state, shape ``(4,)``.
    ///
    /// Returns
    /// -------
    /// float
    fn kinetic_energy(&self, x: &Bound<'_, PyAny>) -> PyResult<f64> {
        Ok(self.plant.kinetic_energy(&state::<4>(x)?))
    }

    /// The potential energy ``V(q)`` in J, zero with both links horizontal.
    ///
    /// Parameters
    /// ----------
    /// x : array_like
    ///     The state, shape ``(4,)``.
    ///
    /// Returns
    /// -------
    /// float
    fn potential_energy(&self, x: &Bound<'_, PyAny>) -> PyResult<f64> {
        Ok(self.plant.potential_energy(&state::<4>(x)?))
    }

    /// The total energy ``1/2 q'^T M q' + V(q)`` in J.
    ///
    /// Parameters
    /// ----------
    /// x : array_like
    ///     The state, shape ``(4,)``.
    ///
    /// Returns
    /// -------
    /// float
    fn energy(&self, x: &Bound<'_, PyAny>) -> PyResult<f64> {
        Ok(self.plant.energy(&state::<4>(x)?))
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let p = &self.plant;
        let args = (
            p.l1,
            p.l2,
            p.r1,
            p.r2,
            p.j1,
            p.j2,
            p.m1,
            p.m2,
            self.g,
            self.friction,
            self.disturbance,
            self.gravity,
        )
            .into_pyobject(py)?;
        Ok((py.get_type::<Self>().into_any(), args))
    }

    fn __repr__(&self) -> String {
        let p = &self.plant;
        format!(
            "TwoLinkRobot(l1={:?}, l2={:?}, r1={:?}, r2={:?}, j1={:?}, j2={:?}, m1={:?}, m2={:?}, g={:?}, \
             friction={}, disturbance={}, gravity={})",
            p.l1,
            p.l2,
            p.r1,
            p.r2,
            p.j1,
            p.j2,
            p.m1,
            p.m2,
            self.g,
            py_bool(self.friction),
            py_bool(self.disturbance),
            py_bool(self.gravity)
        )
    }
}

fn py_bool(value: bool) -> &'static str {
    if value { "True" } else { "False" }
}
