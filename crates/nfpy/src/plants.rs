//! The paper's plants, mirroring `nfplants`: the inverted pendulum (57) and the two-link robot (58)-(60).

use nalgebra::{Matrix2, SMatrix, SVector};
use nfplants::{Plant, Reference};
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

/// A finite time argument.
fn time(t: f64) -> PyResult<f64> {
    if t.is_finite() {
        Ok(t)
    } else {
        Err(error::non_finite("t"))
    }
}

/// One RK4 step with checks: `dt > 0` and finite inputs.
fn rk4<P: Plant<f64, N, U>, const N: usize, const U: usize>(
    plant: &P,
    t: f64,
    x: &Bound<'_, PyAny>,
    u: &Bound<'_, PyAny>,
    dt: f64,
) -> PyResult<SVector<f64, N>> {
    let t = time(t)?;
    let mut x = vector::<N>(x, "x")?;
    let u = vector::<U>(u, "u")?;
    if !dt.is_finite() {
        return Err(error::non_finite("dt"));
    }
    if dt <= 0.0 {
        return Err(error::design(format!("`dt` = {dt} must be strictly positive")));
    }
    nfplants::rk4_step(plant, t, &mut x, &u, dt);
    Ok(x)
}

/// The inverted pendulum on a cart of section 7.1, equation (57): ``n = 1``, ``p = 2``, state ``(theta,
/// theta')`` from upright, input the force on the cart.
///
/// Parameters
/// ----------
/// g : float
///     Gravitational acceleration in m/s^2, ``>= 0``.
/// cart_mass : float
///     ``m_c`` in kg, ``> 0``.
/// pole_mass : float
///     ``m`` in kg, ``> 0``.
/// half_length : float
///     ``l`` in m, ``> 0``.
/// disturbance_amplitude : float
///     The disturbance ``v = amplitude sin t`` in rad/s^2 (0 disables it).
///
/// Raises
/// ------
/// DesignError
///     If a mass or length is not positive or ``g < 0``.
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
/// >>> plant.n_states, plant.n_inputs, plant.relative_degree
/// (2, 1, 2)
/// >>> plant.derivative(0.0, [0.0, 1.0], [0.0]).tolist()
/// [1.0, 0.0]
#[pyclass(module = "neurofuzzy", frozen)]
pub struct InvertedPendulum(nfplants::InvertedPendulum<f64>);

#[pymethods]
impl InvertedPendulum {
    #[new]
    #[pyo3(signature = (g = 9.8, cart_mass = 1.0, pole_mass = 0.1, half_length = 0.5, disturbance_amplitude = 0.5))]
    fn new(g: f64, cart_mass: f64, pole_mass: f64, half_length: f64, disturbance_amplitude: f64) -> PyResult<Self> {
        let plant = nfplants::InvertedPendulum {
            g,
            cart_mass,
            pole_mass,
            half_length,
            disturbance_amplitude,
        };
        from_core(plant.validate())?;
        Ok(Self(plant))
    }

    /// The number of state entries, 2.
    #[getter]
    fn n_states(&self) -> usize {
        2
    }

    /// The number of inputs, 1.
    #[getter]
    fn n_inputs(&self) -> usize {
        1
    }

    /// The relative degree ``p``, 2.
    #[getter]
    fn relative_degree(&self) -> usize {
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
        let dx = self
            .0
            .derivative(time(t)?, &vector::<2>(x, "x")?, &vector::<1>(u, "u")?);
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
        Ok(to_py(py, &self.0.drift(&vector::<2>(x, "x")?)))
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
        matrix_to_py(py, &self.0.gain(&vector::<2>(x, "x")?))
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
        Ok(to_py(py, &self.0.disturbance(time(t)?, &vector::<2>(x, "x")?)))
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
/// l1 : float
///     Length of link 1 in m, ``> 0``.
/// l2 : float
///     Length of link 2 in m, ``> 0``.
/// r1 : float, optional
///     Mass radius of link 1 in m, ``> 0``; default ``l1 / 2``.
/// r2 : float, optional
///     Mass radius of link 2 in m, ``> 0``; default ``l2 / 2``.
/// j1 : float
///     Inertia of joint 1 in kg m^2, ``> 0``.
/// j2 : float
///     Inertia of joint 2 in kg m^2, ``> 0``.
/// m1 : float
///     Mass of link 1 in kg, ``> 0``.
/// m2 : float
///     Mass of link 2 with its load in kg, ``> 0``.
/// g : float
///     Gravitational acceleration in m/s^2, ``>= 0``.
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
///     If a length, mass or inertia is not positive or ``g < 0``.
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
        l1 = 2.0, l2 = 1.6, r1 = None, r2 = None, j1 = 5.0, j2 = 5.0, m1 = 0.5, m2 = 6.35, g = 9.8,
        friction = true, disturbance = true, gravity = true
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        l1: f64,
        l2: f64,
        r1: Option<f64>,
        r2: Option<f64>,
        j1: f64,
        j2: f64,
        m1: f64,
        m2: f64,
        g: f64,
        friction: bool,
        disturbance: bool,
        gravity: bool,
    ) -> PyResult<Self> {
        let mut plant = nfplants::TwoLinkRobot {
            l1,
            l2,
            r1: r1.unwrap_or(0.5 * l1),
            r2: r2.unwrap_or(0.5 * l2),
            j1,
            j2,
            m1,
            m2,
            g,
            ..Default::default()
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
    fn n_states(&self) -> usize {
        4
    }

    /// The number of inputs, 2.
    #[getter]
    fn n_inputs(&self) -> usize {
        2
    }

    /// The relative degree ``p``, 2.
    #[getter]
    fn relative_degree(&self) -> usize {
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
        let dx = self
            .plant
            .derivative(time(t)?, &vector::<4>(x, "x")?, &vector::<2>(u, "u")?);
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
        Ok(to_py(py, &self.plant.drift(&vector::<4>(x, "x")?)))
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
        matrix_to_py(py, &self.plant.gain(&vector::<4>(x, "x")?))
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
        Ok(to_py(py, &self.plant.disturbance(time(t)?, &vector::<4>(x, "x")?)))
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
        Ok(self.plant.kinetic_energy(&vector::<4>(x, "x")?))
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
        Ok(self.plant.potential_energy(&vector::<4>(x, "x")?))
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
        Ok(self.plant.energy(&vector::<4>(x, "x")?))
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
