"""fit_credits on the robot of section 7.2: the nominal G0 at 32 points of the reference (60)."""

from __future__ import annotations

import numpy as np
import pytest

import neurofuzzy as nf


KWARGS: dict[str, object] = dict(
    gain_centres=1 / 0.005,
    gain_spreads=1.0,
    gain_credits=[[1 / 3000, 1 / 2000], [1 / 2000, 1 / 3000]],
    bound_centres=100.0,
    bound_spreads=6.0,
    bound_credits=2.0,
    deadzone=0.01,
    delta=0.02,
    symmetric=True,
    adapt_spreads=False,
)


def robot_design() -> nf.Design:
    labels = [
        nf.Membership.sigmoid_falling(-1.0, 5.0),
        nf.Membership.gaussian(-0.6, 1.0),
        nf.Membership.gaussian(0.6, 1.0),
        nf.Membership.sigmoid_rising(1.0, 5.0),
    ]
    return nf.Design(
        nf.GridRuleBase([0, 1, 2, 3], [labels] * 4),
        [[100.0, 65.0]] * 2,
        gain_centres=1 / 0.005,
        gain_spreads=1.0,
        gain_credits=[[1 / 3000, 1 / 2000], [1 / 2000, 1 / 3000]],
        bound_centres=100.0,
        bound_spreads=6.0,
        bound_credits=2.0,
        deadzone=0.01,
        delta=0.02,
        symmetric=True,
        adapt_spreads=False,
    )


def samples() -> tuple[np.ndarray, np.ndarray]:
    robot, nominal = nf.TwoLinkRobot(), nf.TwoLinkRobot.nominal()
    states = np.array([robot.reference(8.0 * k / 32)[:, :2].ravel() for k in range(32)])
    return states, np.array([nominal.gain(x) for x in states])


def test_minimum_norm_fit_reproduces_the_nominal_gain() -> None:
    d = robot_design()
    states, g0 = samples()
    fit = nf.fit_credits(d, states, g0)
    assert fit["max_residual"] < 1e-8 and fit["rms_residual"] <= fit["max_residual"] and fit["clipped"] == 0
    omega = fit["omega"]
    assert omega.shape == (2, 2, 256) and np.array_equal(omega[0, 1], omega[1, 0])
    # Independently of the reported residual: G^(x_k) = omega_ij . a(x_k) + delta_ij.
    base = nf.GridRuleBase(
        [0, 1, 2, 3],
        [[nf.Membership.sigmoid_falling(-1.0, 5.0), nf.Membership.gaussian(-0.6, 1.0),
          nf.Membership.gaussian(0.6, 1.0), nf.Membership.sigmoid_rising(1.0, 5.0)]] * 4,
    )
    a = base.firing_strengths(states)
    g_hat = np.einsum("ijm,km->kij", omega, a) + np.eye(2)
    assert np.abs(g_hat - g0).max() < 1e-8
    c = nf.Controller(d)
    c.set_parameters(c.parameters.replace(omega=omega))
    assert np.array_equal(c.parameters.omega, omega)


def test_ridge_trades_residual_for_norm_and_arguments_are_checked() -> None:
    d = robot_design()
    states, g0 = samples()
    exact = nf.fit_credits(d, states, g0)
    ridge = nf.fit_credits(d, states, g0, method="ridge", lam=1e-2)
    assert ridge["rms_residual"] > exact["rms_residual"]
    assert np.linalg.norm(ridge["omega"]) < np.linalg.norm(exact["omega"])
    with pytest.raises(nf.DesignError, match="lam"):
        nf.fit_credits(d, states, g0, method="ridge")
    with pytest.raises(nf.DesignError, match="method"):
        nf.fit_credits(d, states, g0, method="lstsq")  # type: ignore[arg-type]
    with pytest.raises(nf.DimensionError, match="`g0` has shape \\(31, 2, 2\\), needs shape \\(32, 2, 2\\)"):
        nf.fit_credits(d, states, g0[1:])
    with pytest.raises(nf.DimensionError, match="`states`"):
        nf.fit_credits(d, states[:, :3], g0)
    with pytest.raises(nf.NonFiniteError):
        nf.fit_credits(d, states * np.nan, g0)
    np.testing.assert_array_equal(nf.fit_credits(d, states.reshape(32, 2, 2), g0)["omega"], exact["omega"])


def test_overflowing_and_oversized_fits_are_refused() -> None:
    d = robot_design()
    states, g0 = samples()
    # A G0 of 1e300 is out of reach of credits bounded by 2: the fit says so with finite numbers (every credit
    # clipped, a residual of the size of G0) instead of returning NaN credits.
    huge = nf.fit_credits(d, states, g0 * 1e300)
    assert np.isfinite(huge["omega"]).all() and np.abs(huge["omega"]).max() <= 2.0
    assert huge["clipped"] > 0 and (np.abs(huge["omega"]) == 2.0).all() and 1e298 < huge["max_residual"] < np.inf
    with pytest.raises(nf.DimensionError, match="K \\* rules <= 16777216"):
        nf.fit_credits(d, np.zeros((70_000, 4)), np.zeros((70_000, 2, 2)))
    # 4096 points over 4096 rules: within the entries, but an SVD of some 7e10 operations.
    labels = [nf.Membership.gaussian(c, 1.0) for c in (-1.0, -0.3, 0.3, 1.0)]
    wide = nf.Design(nf.GridRuleBase([0, 1, 2, 3, 0, 1], [labels] * 6), [[100.0, 65.0]] * 2, **KWARGS)
    assert wide.rules == 4096
    with pytest.raises(nf.DimensionError, match="use fewer points"):
        nf.fit_credits(wide, np.zeros((4096, 4)), np.zeros((4096, 2, 2)))
    with pytest.raises(TypeError, match="`design` must be a Design"):
        nf.fit_credits(nf.Controller(d), states, g0)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="`lam` must be a real number"):
        nf.fit_credits(d, states, g0, method="ridge", lam="0.1")  # type: ignore[arg-type]
