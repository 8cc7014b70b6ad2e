"""mechanics: the helper library of *Lagrangian Mechanics and Rigid Body Motion*.

Conventions used everywhere in the package
------------------------------------------
* SI units, angles in radians, ``g = 9.81 m/s^2`` by default.
* State vectors ``y = (q_1, ..., q_n, qdot_1, ..., qdot_n)``.
* One rotation convention: the report's ZXZ Euler angles,
  ``R = R3(psi) R1(theta) R3(phi)``, rows of ``R`` are the body axes in space components.
* One simulation path: systems expose ``rhs(t, y)``, ``energy(y)`` and
  ``simulate(y0, t_span, t_eval=None, **options)`` returning a :class:`Trajectory`.
"""

# Public names are imported lazily (PEP 562): ``import mechanics`` loads none of sympy, scipy,
# matplotlib or numba; ``from mechanics import LagrangianSystem`` (or ``mechanics.X``) imports the
# submodule that defines the name on first use. ``__all__`` and ``dir(mechanics)`` list every name.
import importlib as _importlib
import sys as _sys
import types as _types

__version__ = "0.1.0"

_SUBMODULE_OF = {
    "StationaryPathError": "action",
    "action": "action",
    "action_hessian": "action",
    "second_variation_eigenvalues": "action",
    "stationary_path": "action",
    "ensemble_lyapunov": "chaos",
    "ensemble_poincare_section": "chaos",
    "ensemble_trajectories": "chaos",
    "flip_time_map": "chaos",
    "largest_lyapunov": "chaos",
    "lyapunov_history": "chaos",
    "poincare_section": "chaos",
    "separation": "chaos",
    "IntegrationError": "integrate",
    "Trajectory": "integrate",
    "simulate": "integrate",
    "as_plain_symbols": "coordinates",
    "chain_rule_residuals": "coordinates",
    "covariance_residual": "coordinates",
    "substitute_coordinates": "coordinates",
    "transformation_jacobian": "coordinates",
    "LagrangianSystem": "lagrangian",
    "NumericLagrangianSystem": "lagrangian",
    "euler_lagrange": "lagrangian",
    "HamiltonianSystem": "hamiltonian",
    "NumericHamiltonianSystem": "hamiltonian",
    "legendre_transform": "hamiltonian",
    "poisson_bracket": "hamiltonian",
    "is_canonical": "hamiltonian",
    "NormalModes": "small_oscillations",
    "normal_modes": "small_oscillations",
    "CoordinateComparison": "simple_systems",
    "central_force_in_two_coordinates": "simple_systems",
    "central_force_lagrangian": "simple_systems",
    "driven_spherical_pendulum_lagrangian": "simple_systems",
    "energy_function": "noether",
    "generalised_momentum": "noether",
    "polar_to_cartesian": "simple_systems",
    "energy_balance": "noether",
    "energy_balance_residual": "noether",
    "noether_charge": "noether",
    "partial_t": "noether",
    "relative_drift": "noether",
    "total_derivative": "noether",
    "DoublePendulum": "pendulums",
    "DrivenDampedPendulum": "pendulums",
    "FoucaultPendulum": "pendulums",
    "SphericalPendulum": "pendulums",
    "bifurcation_diagram": "pendulums",
    "double_pendulum_accelerations": "pendulums",
    "double_pendulum_lagrangian": "pendulums",
    "doubling_threshold": "floquet",
    "floquet_multipliers": "floquet",
    "monodromy": "floquet",
    "periodic_orbit": "floquet",
    "driven_damped_pendulum_lagrangian": "pendulums",
    "spherical_pendulum_lagrangian": "pendulums",
    "stroboscopic_period": "pendulums",
    "contact_point": "poinsot",
    "herpolhode": "poinsot",
    "invariable_plane_distance": "poinsot",
    "invariable_plane_normal": "poinsot",
    "symmetric_top_cone_angles": "poinsot",
    "FreeRigidBody": "rigid_body",
    "body_angular_velocity": "rigid_body",
    "cuboid_inertia": "rigid_body",
    "disc_inertia": "rigid_body",
    "euler_angles": "rigid_body",
    "euler_matrix": "rigid_body",
    "free_top_period": "rigid_body",
    "inertia_tensor": "rigid_body",
    "intermediate_axis_flip_period": "rigid_body",
    "principal_axes": "rigid_body",
    "solid_torus_inertia": "rigid_body",
    "space_angular_velocity": "rigid_body",
    "thin_hoop_inertia": "rigid_body",
    "HeavySymmetricTop": "tops",
    "free_symmetric_top_rates": "tops",
    "OrbitalElements": "orbits",
    "apsidal_angle": "orbits",
    "measured_apsidal_angles": "orbits",
    "orbital_elements": "orbits",
}

__all__ = [
    "DoublePendulum",
    "DrivenDampedPendulum",
    "FoucaultPendulum",
    "SphericalPendulum",
    "bifurcation_diagram",
    "doubling_threshold",
    "floquet_multipliers",
    "monodromy",
    "periodic_orbit",
    "driven_damped_pendulum_lagrangian",
    "stroboscopic_period",
    "double_pendulum_accelerations",
    "double_pendulum_lagrangian",
    "spherical_pendulum_lagrangian",
    "ensemble_lyapunov",
    "ensemble_poincare_section",
    "ensemble_trajectories",
    "flip_time_map",
    "largest_lyapunov",
    "lyapunov_history",
    "poincare_section",
    "separation",
    "IntegrationError",
    "LagrangianSystem",
    "NumericLagrangianSystem",
    "Trajectory",
    "euler_lagrange",
    "HamiltonianSystem",
    "NumericHamiltonianSystem",
    "legendre_transform",
    "poisson_bracket",
    "is_canonical",
    "NormalModes",
    "normal_modes",
    "CoordinateComparison",
    "central_force_in_two_coordinates",
    "central_force_lagrangian",
    "driven_spherical_pendulum_lagrangian",
    "energy_function",
    "generalised_momentum",
    "polar_to_cartesian",
    "simulate",
    "as_plain_symbols",
    "chain_rule_residuals",
    "covariance_residual",
    "substitute_coordinates",
    "transformation_jacobian",
    "energy_balance",
    "energy_balance_residual",
    "noether_charge",
    "partial_t",
    "relative_drift",
    "total_derivative",
    "StationaryPathError",
    "action",
    "action_hessian",
    "second_variation_eigenvalues",
    "stationary_path",
    "contact_point",
    "herpolhode",
    "invariable_plane_distance",
    "invariable_plane_normal",
    "symmetric_top_cone_angles",
    "FreeRigidBody",
    "body_angular_velocity",
    "cuboid_inertia",
    "disc_inertia",
    "euler_angles",
    "euler_matrix",
    "free_top_period",
    "inertia_tensor",
    "intermediate_axis_flip_period",
    "principal_axes",
    "solid_torus_inertia",
    "space_angular_velocity",
    "thin_hoop_inertia",
    "HeavySymmetricTop",
    "free_symmetric_top_rates",
    "OrbitalElements",
    "apsidal_angle",
    "measured_apsidal_angles",
    "orbital_elements",
    "in_browser",
]

def in_browser() -> bool:
    """Whether this Python runs in the reader's browser (the live book: Pyodide, WebAssembly).

    There the package has no numba and runs its plain-Python paths, a few times slower than a
    desktop kernel; a chapter uses it to choose lighter settings for a heavy cell in the live book
    (fewer steps, a shorter span), and says so beside the cell.

    Returns
    -------
    bool
        ``True`` under Pyodide (``sys.platform == "emscripten"``), ``False`` elsewhere.

    Examples
    --------
    >>> from mechanics import in_browser
    >>> n_steps = 10_000 if in_browser() else 100_000
    >>> in_browser()
    False
    """
    return _sys.platform == "emscripten"


_SUBMODULES = ("action", "chaos", "constrained", "coordinates", "diagrams", "floquet", "hamiltonian", "hoop",
               "inertia", "integrate", "lagrangian", "listings", "measure", "noether", "orbits", "oscillations",
               "pendulums", "plotting", "poinsot", "rigid_body", "rotations", "simple_systems", "small_oscillations",
               "tops", "widgets")


def __getattr__(name):
    module = _SUBMODULE_OF.get(name)
    if module is not None:
        value = getattr(_importlib.import_module(f".{module}", __name__), name)
        globals()[name] = value  # later look-ups are ordinary attribute reads
        return value
    if name in _SUBMODULES:
        return _importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__) | set(_SUBMODULES))


class _Package(_types.ModuleType):
    """The package module: the import system binds each loaded submodule to its name here, and
    ``mechanics.action`` is the function :func:`mechanics.action.action`, not its module (as it was
    when the names were imported eagerly)."""

    def __setattr__(self, name, value):
        if name in _SUBMODULE_OF and isinstance(value, _types.ModuleType) and value.__name__ == f"{__name__}.{name}":
            value = getattr(value, name)
        super().__setattr__(name, value)


_sys.modules[__name__].__class__ = _Package
