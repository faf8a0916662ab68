"""The loop that owns the MuJoCo data: physics, observers, sensing and controller, one control
period at a time, with the robot's randomisation and rendering.

:class:`~lipm_push_env.sim.simulation.Simulation` steps the physics, runs the observers, hands the
controller what the robot senses (:class:`~lipm_push_env.sim.randomize.Sensing`: delay, noise,
offset) and measures what the environment scores (ZMP, gap, collision, fall);
:mod:`~lipm_push_env.sim.randomize` draws and applies the perturbations of the robot's physics
and sensing; :mod:`~lipm_push_env.sim.rendering` makes offscreen frames and the "human" window.
It imports :mod:`lipm_push_env.core`, :mod:`lipm_push_env.robot` and :mod:`lipm_push_env.control`.
"""
