"""The MuJoCo biped: every name of ``assets/biped.xml`` once, loading it with the parameter sets
applied, the addresses the controller reads, and the obstacle's set-up.

:mod:`~lipm_push_env.robot.names` spells each body, joint, site and sensor name once;
:mod:`~lipm_push_env.robot.model` builds the ``MjModel`` and the :class:`~lipm_push_env.robot.model.Biped`
of addresses and link lengths, and configures the obstacle (wall, sliding or viscous box, board).
It imports only :mod:`lipm_push_env.core` (and MuJoCo).
"""
