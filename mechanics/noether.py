"""Conservation laws of a Lagrangian system: total and explicit time derivatives, Noether charges.

The chapter on Noether's theorem (report section 2.1.5) needs to tell apart two derivatives of a
function ``H(q, q', t)`` of the state and the time:

* the **total** derivative along the motion, ``dH/dt = sum_a (dH/dq_a q'_a + dH/dq'_a q''_a) + dH/dt``
  with ``q''`` taken from the equations of motion (:func:`total_derivative`); ``H`` is conserved
  exactly when it vanishes;
* the **explicit** (partial) derivative ``dH/dt`` at fixed ``q`` and ``q'`` (:func:`partial_t`).

The numeric energy function ``h(t, y) = sum q' dL/dq' - L`` (:func:`energy_function`) and
generalised momentum ``p(t, y) = dL/dq'`` (:func:`generalised_momentum`) of any system, also when
``L`` depends on ``t`` (their symbolic forms are :attr:`LagrangianSystem.energy_function` and
:attr:`LagrangianSystem.momenta`). Also here: the Noether charge of a one-parameter family of transformations
(:func:`noether_charge`), the energy-balance identity ``dh/dt = -dL/dt (partial)``
(:func:`energy_balance_residual` symbolically, :func:`energy_balance` along a trajectory) and
the relative drift of a sampled quantity (:func:`relative_drift`).

Coordinates are sympy functions ``q_a(t)`` of the system's time symbol; numeric states follow
the package convention ``y = (q_1..q_n, q'_1..q'_n)``. SI units.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np
import sympy as sp

from .integrate import Trajectory
from .lagrangian import LagrangianSystem
from ._common import _lambdify_state

__all__ = ["total_derivative", "partial_t", "noether_charge", "energy_balance_residual",
           "energy_balance", "relative_drift", "energy_function", "generalised_momentum"]


def _check_system(system) -> LagrangianSystem:
    if not isinstance(system, LagrangianSystem):
        raise ValueError(f"system must be a LagrangianSystem, got {type(system).__name__}")
    return system


def energy_function(system: LagrangianSystem, parameter_values: Mapping | None = None):
    """Numeric energy function ``h(t, y) = sum q' dL/dq' - L``, also for time-dependent ``L``.

    The numeric form of :attr:`LagrangianSystem.energy_function`. Where ``L`` depends explicitly
    on ``t`` this ``h`` is defined but not conserved: ``dh/dt = -dL/dt`` (partial derivative)
    along the motion (:func:`energy_balance`); where it does not, ``h`` is the conserved energy.

    Parameters
    ----------
    system : LagrangianSystem
        The system.
    parameter_values : mapping, optional
        Numeric value of every parameter of ``L``, keyed by symbol or by name (as for
        ``system.to_numeric``).

    Returns
    -------
    callable
        ``h(t, y)`` in J: ``y = (q_1..q_n, q'_1..q'_n)`` of shape ``(2n,)`` or ``(2n, N)``, ``t`` a
        scalar or of shape ``(N,)``; the result has the broadcast shape (``()`` or ``(N,)``).

    Raises
    ------
    ValueError
        If ``system`` is not a :class:`LagrangianSystem`, a parameter has no value or a value is
        not finite; the returned function raises it for a ``y`` of the wrong shape.

    Examples
    --------
    >>> import sympy as sp
    >>> from mechanics import LagrangianSystem, energy_function
    >>> t, m, k = sp.symbols("t m k", positive=True); x = sp.Function("x")(t)
    >>> spring = LagrangianSystem(m * x.diff(t)**2 / 2 - k * x**2 / 2, [x], t)
    >>> h = energy_function(spring, {"m": 2.0, "k": 8.0})
    >>> float(h(0.0, [0.5, 1.0]))            # m x'^2/2 + k x^2/2
    2.0
    """
    system = _check_system(system)
    return _lambdify_state(system, system.energy_function, parameter_values or {})


def generalised_momentum(system: LagrangianSystem, coordinate, parameter_values: Mapping | None = None):
    """Numeric generalised momentum ``p(t, y) = dL/dq'`` of one coordinate.

    The numeric form of ``system.momenta[coordinate]``; conserved along every motion when the
    coordinate is cyclic (:attr:`LagrangianSystem.conserved_momenta`).

    Parameters
    ----------
    system : LagrangianSystem
        The system.
    coordinate : sympy function of t
        One of ``system.coordinates``, e.g. ``phi(t)``.
    parameter_values : mapping, optional
        Numeric value of every parameter of ``L`` (as for ``system.to_numeric``).

    Returns
    -------
    callable
        ``p(t, y)`` (kg m^2/s for an angle, kg m/s for a length), called like the function
        returned by :func:`energy_function`.

    Raises
    ------
    ValueError
        If ``coordinate`` is not a coordinate of ``system``, ``system`` is not a
        :class:`LagrangianSystem` or a parameter value is missing or not finite.

    Examples
    --------
    >>> from mechanics import central_force_lagrangian, generalised_momentum
    >>> polar = central_force_lagrangian("polar")
    >>> r, phi = polar.coordinates
    >>> p_phi = generalised_momentum(polar, phi, {"m": 2.0, "k": 1.0})
    >>> float(p_phi(0.0, [1.5, 0.0, 0.0, 0.4]))     # m r^2 phi'
    1.8
    """
    system = _check_system(system)
    if coordinate not in system.coordinates:
        raise ValueError(f"coordinate {coordinate} is not one of {system.coordinates}")
    return _lambdify_state(system, system.momenta[coordinate], parameter_values or {})


def total_derivative(system: LagrangianSystem, expr):
    """Total time derivative of ``expr(q, q', t)`` along the motion of ``system``.

    Parameters
    ----------
    system : LagrangianSystem
        Supplies the time symbol, the coordinates ``q_a(t)`` and the accelerations.
    expr : sympy expression
        A function of the coordinates, their first derivatives and ``t``.

    Returns
    -------
    sympy expression
        ``dH/dt`` by the chain rule, with every ``q_a''`` replaced by the acceleration from the
        equations of motion (not simplified). ``expr`` is conserved when this simplifies to 0.

    Raises
    ------
    ValueError
        If ``system`` is not a :class:`~mechanics.LagrangianSystem`.

    Examples
    --------
    >>> import sympy as sp
    >>> from mechanics import LagrangianSystem, total_derivative
    >>> t = sp.Symbol('t'); m, g, l = sp.symbols('m g l', positive=True)
    >>> theta, phi = sp.Function('theta')(t), sp.Function('phi')(t)
    >>> # the spherical pendulum: phi is cyclic, and L does not depend on t
    >>> L = m * l**2 * (theta.diff(t)**2 + sp.sin(theta)**2 * phi.diff(t)**2) / 2 + m * g * l * sp.cos(theta)
    >>> pendulum = LagrangianSystem(L, [theta, phi], t)
    >>> sp.simplify(total_derivative(pendulum, m * l**2 * sp.sin(theta)**2 * phi.diff(t)))  # p_phi is conserved
    0
    >>> sp.simplify(total_derivative(pendulum, phi.diff(t)) + 2 * phi.diff(t) * theta.diff(t) / sp.tan(theta))  # phi'' = -2 theta' phi' cot(theta)
    0
    """
    system = _check_system(system)
    t = system.t
    d = sp.diff(sp.sympify(expr), t)  # the chain rule through q(t) and q'(t)
    return d.subs({q.diff(t, 2): a for q, a in system.accelerations.items()})


def partial_t(system: LagrangianSystem, expr):
    """Explicit (partial) time derivative of ``expr(q, q', t)``, with ``q`` and ``q'`` held fixed.

    Parameters
    ----------
    system : LagrangianSystem
        Supplies the time symbol and the coordinates.
    expr : sympy expression
        A function of the coordinates, their first derivatives and ``t``.

    Returns
    -------
    sympy expression
        ``dH/dt`` at fixed ``(q, q')``, written again in ``q(t)``, ``q'(t)``. Zero when ``expr``
        does not depend on ``t`` explicitly (which does **not** make it conserved).

    Raises
    ------
    ValueError
        If ``system`` is not a :class:`~mechanics.LagrangianSystem`.

    Examples
    --------
    >>> import sympy as sp
    >>> from mechanics import LagrangianSystem, partial_t
    >>> t = sp.Symbol('t'); m, g, l = sp.symbols('m g l', positive=True)
    >>> theta, phi = sp.Function('theta')(t), sp.Function('phi')(t)
    >>> # the spherical pendulum: phi is cyclic, and L does not depend on t
    >>> L = m * l**2 * (theta.diff(t)**2 + sp.sin(theta)**2 * phi.diff(t)**2) / 2 + m * g * l * sp.cos(theta)
    >>> pendulum = LagrangianSystem(L, [theta, phi], t)
    >>> partial_t(pendulum, t * theta.diff(t) + theta**2)
    Derivative(theta(t), t)
    """
    system = _check_system(system)
    n = len(system.coordinates)
    qs, us = sp.symbols(f"_pq0:{n}"), sp.symbols(f"_pu0:{n}")
    plain = sp.sympify(expr).subs(dict(zip(system.velocities, us))).subs(dict(zip(system.coordinates, qs)))
    d = sp.diff(plain, system.t)
    return d.subs(dict(zip(qs, system.coordinates))).subs(dict(zip(us, system.velocities)))


def noether_charge(system: LagrangianSystem, transformation, parameter):
    """Noether charge ``I = sum_a (dL/dq'_a) K_a`` of a family of transformations ``q -> Q(q, s)``.

    Parameters
    ----------
    system : LagrangianSystem
        The system whose Lagrangian is transformed.
    transformation : sequence of sympy expressions
        ``Q_a(q, s)``, one per coordinate, with ``Q(q, 0) = q``.
    parameter : sympy Symbol
        The family parameter ``s``.

    Returns
    -------
    charge : sympy expression
        ``I(q, q', t)`` with the generator ``K_a = dQ_a/ds`` at ``s = 0``.
    invariance : sympy expression
        ``L(Q, dQ/dt, t) - L(q, q', t)``, simplified: zero when the family is a symmetry (then
        ``charge`` is conserved along every motion).

    Raises
    ------
    ValueError
        If the number of components differs from the number of coordinates or ``Q(q, 0) != q``.

    Examples
    --------
    >>> import sympy as sp
    >>> from mechanics import LagrangianSystem, noether_charge
    >>> t = sp.Symbol('t'); m, g, l = sp.symbols('m g l', positive=True)
    >>> theta, phi = sp.Function('theta')(t), sp.Function('phi')(t)
    >>> # the spherical pendulum: phi is cyclic, and L does not depend on t
    >>> L = m * l**2 * (theta.diff(t)**2 + sp.sin(theta)**2 * phi.diff(t)**2) / 2 + m * g * l * sp.cos(theta)
    >>> pendulum = LagrangianSystem(L, [theta, phi], t)
    >>> s = sp.Symbol('s')
    >>> charge, invariance = noether_charge(pendulum, [theta, phi + s], s)  # rotation about the vertical
    >>> charge, invariance
    (l**2*m*sin(theta(t))**2*Derivative(phi(t), t), 0)
    """
    system = _check_system(system)
    Q = [sp.sympify(c) for c in transformation]
    if len(Q) != len(system.coordinates):
        raise ValueError(f"transformation must have {len(system.coordinates)} components, got {len(Q)}")
    if any(sp.simplify(c.subs(parameter, 0) - q) != 0 for c, q in zip(Q, system.coordinates)):
        raise ValueError("transformation must reduce to the identity at parameter = 0")
    t = system.t
    subs = {q.diff(t): c.diff(t) for q, c in zip(system.coordinates, Q)}
    subs.update({q: c for q, c in zip(system.coordinates, Q)})
    invariance = sp.simplify(system.L.subs(subs, simultaneous=True) - system.L)
    K = [c.diff(parameter).subs(parameter, 0) for c in Q]
    charge = sum(system.momenta[q] * k for q, k in zip(system.coordinates, K))
    return charge, invariance


def energy_balance_residual(system: LagrangianSystem):
    """Residual of ``dh/dt = -dL/dt (partial) + sum_a q'_a E_a`` for an arbitrary path (should be 0).

    ``h = sum q' dL/dq' - L`` is the energy function and ``E_a = d/dt dL/dq'_a - dL/dq_a`` the
    Euler-Lagrange expressions; the identity holds by the chain rule alone, for any path, and
    gives ``dh/dt = -dL/dt`` along solutions (``E_a = 0``).

    Parameters
    ----------
    system : LagrangianSystem
        The system; its ``L`` may depend on ``t`` explicitly.

    Returns
    -------
    sympy expression
        ``dh/dt + dL/dt (partial) - sum_a q'_a E_a``, expanded (identically 0).

    Raises
    ------
    ValueError
        If ``system`` is not a :class:`~mechanics.LagrangianSystem`.

    Examples
    --------
    >>> import sympy as sp
    >>> from mechanics import LagrangianSystem, energy_balance_residual
    >>> t = sp.Symbol('t'); m, k, w = sp.symbols('m k omega', positive=True); x = sp.Function('x')(t)
    >>> driven = LagrangianSystem(m * x.diff(t)**2 / 2 - k * x**2 / 2 + x * sp.cos(w * t), [x], t)
    >>> energy_balance_residual(driven)
    0
    """
    system = _check_system(system)
    euler = sum(v * eq.lhs for v, eq in zip(system.velocities, system.equations))
    return sp.expand(sp.diff(system.energy_function, system.t) + partial_t(system, system.L) - euler)


def energy_balance(system: LagrangianSystem, trajectory: Trajectory, parameter_values: Mapping | None = None):
    """Change of the energy function along a trajectory, and the same change from ``-dL/dt (partial)``.

    Parameters
    ----------
    system : LagrangianSystem
        The symbolic system (its ``L`` may depend on ``t``).
    trajectory : Trajectory
        A solution of ``system.to_numeric(parameter_values)``, ``y = (q..., q'...)``.
    parameter_values : mapping, optional
        Numeric values of the parameters of ``L`` (as for ``to_numeric``).

    Returns
    -------
    delta_h : ndarray, shape (N,)
        ``h(t) - h(t_0)`` (J).
    work : ndarray, shape (N,)
        ``-integral_{t_0}^{t} dL/dt (partial) dt'`` by the trapezoid rule (J); equal to
        ``delta_h`` up to the quadrature and integration error.

    Raises
    ------
    ValueError
        If ``system`` is not a :class:`~mechanics.LagrangianSystem`, or ``trajectory`` is not a :class:`~mechanics.Trajectory`.

    Examples
    --------
    >>> import numpy as np, sympy as sp
    >>> from mechanics import LagrangianSystem, energy_balance
    >>> t = sp.Symbol('t'); x = sp.Function('x')(t)
    >>> # a spring whose stiffness grows, k(t) = 1 + t / 10 (m = 1 kg): h = T + V is not conserved
    >>> spring = LagrangianSystem(x.diff(t)**2 / 2 - (1 + t / 10) * x**2 / 2, [x], t)
    >>> traj = spring.to_numeric().simulate([1.0, 0.0], (0.0, 5.0), t_eval=np.linspace(0.0, 5.0, 2001), rtol=1e-10, atol=1e-12)
    >>> delta_h, work = energy_balance(spring, traj)
    >>> round(float(delta_h[-1]), 4), round(float(work[-1]), 4)
    (0.1054, 0.1054)
    """
    from scipy.integrate import cumulative_trapezoid

    system = _check_system(system)
    if not isinstance(trajectory, Trajectory):
        raise ValueError(f"trajectory must be a Trajectory, got {type(trajectory).__name__}")
    values = dict(parameter_values or {})
    h = energy_function(system, values)(trajectory.t, trajectory.y)
    dLdt = _lambdify_state(system, partial_t(system, system.L), values)(trajectory.t, trajectory.y)
    work = -cumulative_trapezoid(dLdt, trajectory.t, initial=0.0)
    return h - h[0], work


def relative_drift(values) -> np.ndarray:
    """Relative drift ``|I(t) - I(t_0)| / max |I|`` of a sampled quantity ``I`` (shape ``(N,)``).

    Parameters
    ----------
    values : array_like, shape (N,)
        Samples ``I(t_0), I(t_1), ...`` of a quantity that should be conserved.

    Returns
    -------
    ndarray, shape (N,)
        ``|I(t_k) - I(t_0)| / max_k |I(t_k)|`` (dimensionless).

    Raises
    ------
    ValueError
        If ``values`` is empty, not finite, or identically zero (no scale to compare with).

    Examples
    --------
    >>> from mechanics import relative_drift
    >>> relative_drift([2.0, 2.01, 1.98])
    array([0.        , 0.00497512, 0.00995025])
    """
    v = np.asarray(values, dtype=float)
    if v.ndim != 1 or v.size == 0 or not np.all(np.isfinite(v)):
        raise ValueError("values must be a non-empty 1-d array of finite numbers")
    scale = np.max(np.abs(v))
    if scale == 0.0:
        raise ValueError("values must not be identically zero (the drift is relative to max |values|)")
    return np.abs(v - v[0]) / scale
