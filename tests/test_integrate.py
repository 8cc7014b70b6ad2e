"""Tests of the one simulation entry point, :func:`mechanics.integrate.simulate`."""

import numpy as np
import pytest

from mechanics import IntegrationError, Trajectory, simulate


def oscillator(t, y):
    """x'' = -x as a first-order system, y = (x, x')."""
    return np.array([y[1], -y[0]])


def test_harmonic_oscillator_matches_exact_solution():
    t_eval = np.linspace(0.0, 20.0, 201)
    traj = simulate(oscillator, [1.0, 0.0], (0.0, 20.0), t_eval=t_eval)
    assert isinstance(traj, Trajectory)
    assert traj.t.shape == (201,) and traj.y.shape == (2, 201)
    assert len(traj) == 201 and traj.n_state == 2
    np.testing.assert_allclose(traj.t, t_eval)
    assert np.max(np.abs(traj.y[0] - np.cos(t_eval))) < 1e-8
    assert np.max(np.abs(traj.y[1] + np.sin(t_eval))) < 1e-8
    assert traj.nfev > 0 and traj.method == "DOP853"


def test_energy_of_oscillator_conserved_over_many_periods():
    # 50 periods at the default tolerances: relative drift of x^2 + x'^2 well below 1e-8
    traj = simulate(oscillator, [0.3, 0.4], (0.0, 100 * np.pi))
    e = traj.y[0] ** 2 + traj.y[1] ** 2
    assert np.max(np.abs(e / e[0] - 1)) < 1e-8


def test_backward_integration_returns_to_start():
    fwd = simulate(oscillator, [1.0, 0.0], (0.0, 5.0))
    back = simulate(oscillator, fwd.y[:, -1], (5.0, 0.0))
    assert back.t[0] == 5.0 and back.t[-1] == 0.0
    np.testing.assert_allclose(back.y[:, -1], [1.0, 0.0], atol=1e-8)


def test_solver_steps_returned_without_t_eval():
    traj = simulate(oscillator, [1.0, 0.0], (0.0, 1.0))
    assert traj.t[0] == 0.0 and traj.t[-1] == 1.0
    assert np.all(np.diff(traj.t) > 0)


def test_other_scipy_method():
    traj = simulate(oscillator, [1.0, 0.0], (0.0, 2.0), method="RK45", rtol=1e-9, atol=1e-12,
                    t_eval=[2.0])
    assert traj.method == "RK45"
    assert abs(traj.y[0, -1] - np.cos(2.0)) < 1e-7


def test_events_are_reported():
    def crossing(t, y):
        return y[0]

    traj = simulate(oscillator, [1.0, 0.0], (0.0, 5.0), events=crossing)
    (t_events,) = traj.info["t_events"]
    np.testing.assert_allclose(t_events, [np.pi / 2, 3 * np.pi / 2], atol=1e-9)


def test_blow_up_raises_integration_error_with_solver_message():
    # y' = y^2, y(0) = 1 has the solution 1/(1 - t), which blows up at t = 1
    with pytest.raises(IntegrationError, match="step size") as info:
        simulate(lambda t, y: y ** 2, [1.0], (0.0, 2.0))
    assert "integration failed at t = 1" in str(info.value)
    assert isinstance(info.value, RuntimeError)


def test_blow_up_before_the_singularity_is_fine():
    traj = simulate(lambda t, y: y ** 2, [1.0], (0.0, 0.9), t_eval=[0.9])
    assert abs(traj.y[0, -1] - 10.0) < 1e-7


@pytest.mark.parametrize("y0", [[np.nan, 0.0], [np.inf, 0.0], [[1.0, 0.0]], "abc"])
def test_bad_initial_state(y0):
    with pytest.raises(ValueError, match="y0"):
        simulate(oscillator, y0, (0.0, 1.0))


@pytest.mark.parametrize("t_span", [1.0, (0.0,), (0.0, 1.0, 2.0), (1.0, 1.0), (0.0, np.nan), (0.0, np.inf),
                                    ("a", 1.0)])
def test_bad_time_span(t_span):
    with pytest.raises(ValueError, match="t_span"):
        simulate(oscillator, [1.0, 0.0], t_span)


@pytest.mark.parametrize("t_eval", [[], [0.0, 2.0], [0.5, 0.2], [0.1, 0.1], [0.0, np.nan], [[0.1, 0.2]]])
def test_bad_t_eval(t_eval):
    with pytest.raises(ValueError, match="t_eval"):
        simulate(oscillator, [1.0, 0.0], (0.0, 1.0), t_eval=t_eval)


def test_t_eval_backwards_must_decrease():
    traj = simulate(oscillator, [1.0, 0.0], (1.0, 0.0), t_eval=[1.0, 0.5, 0.0])
    assert traj.y.shape == (2, 3)
    with pytest.raises(ValueError, match="t_eval"):
        simulate(oscillator, [1.0, 0.0], (1.0, 0.0), t_eval=[0.0, 0.5])


@pytest.mark.parametrize("name, value", [("rtol", 0.0), ("rtol", -1e-6), ("atol", 0.0), ("atol", np.nan),
                                         ("max_step", 0.0), ("max_step", -1.0)])
def test_bad_tolerances(name, value):
    with pytest.raises(ValueError, match=name):
        simulate(oscillator, [1.0, 0.0], (0.0, 1.0), **{name: value})


def test_non_finite_initial_rate_fails_fast():
    # a NaN rate at the start used to make solve_ivp's initial step NaN and loop forever
    with pytest.raises(ValueError, match="not finite"):
        simulate(lambda t, y: y * np.nan, [1.0], (0.0, 1.0))


def test_rate_of_wrong_shape():
    with pytest.raises(ValueError, match="shape"):
        simulate(lambda t, y: np.zeros(3), [1.0, 2.0], (0.0, 1.0))


def test_nan_during_integration_raises_integration_error():
    def rhs(t, y):
        return y if t < 0.5 else y * np.nan

    with pytest.raises(IntegrationError):
        simulate(rhs, [1.0], (0.0, 1.0))


def test_trajectory_checks_shapes():
    with pytest.raises(ValueError, match="shape"):
        Trajectory(t=np.zeros(3), y=np.zeros((2, 4)))
    traj = Trajectory(t=[0, 1], y=[[0, 1], [2, 3]])
    assert traj.y.dtype == float and "samples=2" in repr(traj)


# -- named trajectories (the state names a system's rhs carries) -----------------------------------

def _named_oscillator():
    def rhs(t, y):
        return np.array([y[1], -y[0]])
    rhs.state_names = {"coordinates": ("x",)}
    return rhs


@pytest.mark.parametrize("method", ["DOP853", "RK45", "gauss-legendre"])
def test_simulate_names_rows_from_the_rhs(method):
    traj = simulate(_named_oscillator(), [1.0, 0.0], (0.0, 2.0), t_eval=[0.0, 1.0, 2.0], method=method)
    assert traj.names == ("x", "x_dot") and traj.coordinates == ("x",)
    np.testing.assert_allclose(traj["x"], np.cos(traj.t), atol=1e-6)
    np.testing.assert_allclose(traj.qdot[0], -np.sin(traj.t), atol=1e-6)


def test_simulate_leaves_names_off_when_they_do_not_fit_the_state():
    rhs = _named_oscillator()

    def three(t, y):
        return -y
    three.state_names = rhs.state_names      # names for 2 rows, a state of 3
    traj = simulate(three, [1.0, 2.0, 3.0], (0.0, 1.0))
    assert traj.names is None
    np.testing.assert_allclose(traj.y[:, -1], np.exp(-1.0) * np.array([1.0, 2.0, 3.0]), rtol=1e-9)


def test_plain_trajectory_fields_unchanged():
    traj = simulate(oscillator, [1.0, 0.0], (0.0, 1.0), t_eval=[0.0, 1.0])
    assert traj.names is None and traj.coordinates is None and traj.symbols is None
    same = Trajectory(traj.t, traj.y, traj.nfev, traj.method, traj.info)   # the old positional form
    assert same.nfev == traj.nfev and same.info is traj.info
