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

from .action import (StationaryPathError, action, action_hessian, second_variation_eigenvalues,
                     stationary_path)
from .chaos import (ensemble_lyapunov, ensemble_poincare_section, ensemble_trajectories, flip_time_map,
                    largest_lyapunov, lyapunov_history, poincare_section, separation)
from .integrate import IntegrationError, Trajectory, simulate
from .coordinates import (as_plain_symbols, chain_rule_residuals, covariance_residual, substitute_coordinates,
                          transformation_jacobian)
from .lagrangian import LagrangianSystem, NumericLagrangianSystem, euler_lagrange
from .hamiltonian import HamiltonianSystem, NumericHamiltonianSystem, legendre_transform, poisson_bracket
from .small_oscillations import NormalModes, normal_modes
from .simple_systems import (CoordinateComparison, central_force_in_two_coordinates, central_force_lagrangian,
                             driven_spherical_pendulum_lagrangian, polar_to_cartesian)
from .noether import (energy_balance, energy_balance_residual, energy_function, generalised_momentum, noether_charge,
                      partial_t, relative_drift, total_derivative)
from .pendulums import (DoublePendulum, DrivenDampedPendulum, FoucaultPendulum, SphericalPendulum, bifurcation_diagram,
                        double_pendulum_accelerations, double_pendulum_lagrangian, doubling_threshold,
                        driven_damped_pendulum_lagrangian,
                        spherical_pendulum_lagrangian, stroboscopic_period)
from .poinsot import (contact_point, herpolhode, invariable_plane_distance, invariable_plane_normal,
                      symmetric_top_cone_angles)
from .rigid_body import (FreeRigidBody, body_angular_velocity, cuboid_inertia, disc_inertia, euler_angles,
                         euler_matrix, free_top_period, inertia_tensor, intermediate_axis_flip_period,
                         principal_axes, solid_torus_inertia, space_angular_velocity, thin_hoop_inertia)
from .tops import HeavySymmetricTop, free_symmetric_top_rates

__version__ = "0.1.0"

__all__ = [
    "DoublePendulum",
    "DrivenDampedPendulum",
    "FoucaultPendulum",
    "SphericalPendulum",
    "bifurcation_diagram",
    "doubling_threshold",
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
]
