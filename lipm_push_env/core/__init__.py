"""The paper's mathematics and the parameter sets: the bottom layer, pure numpy.

:mod:`~lipm_push_env.core.lipm` holds the equations of *Collision Avoidance Method of Humanoid
Robot with Arm Force* (eqs. 5-32: the LIPM and its orbital energy, the arm spring added to it, the
extended orbital energy, ``l_stop``, walking against a constant force) as pure functions, each
citing its equation. :mod:`~lipm_push_env.core.params` holds the frozen, validated parameter
dataclasses in SI units (gait, arm, servos, simulation, the push controller, the obstacle, the
residual) that every layer above reads. This layer imports nothing else of the package.
"""
