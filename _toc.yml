# Parts mirror the report's chapters.
format: jb-book
root: book/01_introduction
parts:
  - caption: Lagrangian mechanics
    numbered: true
    chapters:
      - file: book/02_1_least_action
      - file: book/02_2_lagrange_equations
      - file: book/02_2b_constraints
      - file: book/02_3_noether
      - file: book/02_3b_hamiltonian
      - file: book/02_3c_small_oscillations
      - file: book/02_3d_your_own_system
  - caption: Rigid body motion
    numbered: true
    chapters:
      - file: book/02_4_rigid_body_kinematics
      - file: book/02_5_inertia_tensor
      - file: book/02_6_euler_equations
      - file: book/02_6b_poinsot
      - file: book/02_7_euler_angles
  - caption: Applications
    numbered: true
    chapters:
      - file: book/03_0_central_forces
      - file: book/03_1_spherical_pendulum
      - file: book/03_1b_rotating_frames
      - file: book/03_2_double_pendulum
      - file: book/03_2b_canonical_theory
      - file: book/03_3_integrable_vs_chaotic
      - file: book/03_3b_driven_damped_pendulum
      - file: book/03_4_free_tops
      - file: book/03_5_heavy_symmetric_top
      - file: book/03_6_stability_of_motion
      - file: book/03_7_rolling_without_slipping
      - file: book/04_conclusion
  - caption: Appendices
    chapters:
      - file: book/notation
      - file: book/A1_matlab_listings
      - file: book/A2_long_time_integration
      - file: book/errata
      # the API reference of the library, grouped by task (pages generated from the docstrings)
      - file: book/api/index
        sections:
          - file: book/api/derive
          - file: book/api/simulate
          - file: book/api/analyse
          - file: book/api/systems
          - file: book/api/rigid_bodies
          - file: book/api/draw
      - file: book/references
