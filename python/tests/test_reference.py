"""Independent references: scipy solve_ivp for a turning circle; the acceptance numbers."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import vmm

DEG = math.pi / 180


def test_turning_circle_tactical_diameter(ship, truth):
    m = vmm.predict(ship, truth, "turning:35", speed=0.96177, thrust=10.8529, rudder_rate=14.9)
    assert m.tactical_diameter == pytest.approx(14.7124, rel=5e-4)
    assert m.imo == "pass"


def test_turning_circle_against_solve_ivp(ship, truth):
    U, T, rate, A = 0.96177, 10.8529, 14.9 * DEG, 35 * DEG
    met, tr = vmm.simulate(ship, truth, "turning:35", speed=U, thrust=T, rudder_rate=14.9,
                           rtol=1e-11, atol=1e-13)
    f = vmm.dynamics(ship, truth)
    t = tr["time"]
    # the rudder moves at the rudder rate from 0 at t = 0 to 35 deg, then holds
    t_ramp = A / rate
    assert tr["delta"][0] == 0 and np.interp(t_ramp + 1, t, tr["delta"]) == pytest.approx(A, rel=1e-12)
    x0 = [tr[k][0] for k in ("x0", "y0", "psi", "u", "v", "r")]
    seg1 = solve_ivp(lambda s, x: f(x, rate * s, T), (0, t_ramp), x0, rtol=1e-12, atol=1e-14, method="DOP853",
                     dense_output=True)
    seg2 = solve_ivp(lambda s, x: f(x, A, T), (t_ramp, t[-1]), seg1.y[:, -1], rtol=1e-12, atol=1e-14,
                     method="DOP853", dense_output=True)
    ref = np.array([seg1.sol(s) if s <= t_ramp else seg2.sol(s) for s in t])
    for j, k in enumerate(("x0", "y0", "psi", "u", "v", "r")):
        np.testing.assert_allclose(tr[k], ref[:, j], rtol=0, atol=1e-6, err_msg=k)


def test_dataframe(ship, truth):
    pd = pytest.importorskip("pandas")
    _, df = vmm.simulate(ship, truth, "zigzag:10/10", speed=0.96177, thrust=10.8529, dataframe=True)
    assert isinstance(df, pd.DataFrame) and list(df.columns[:4]) == ["time", "x0", "y0", "psi"]
