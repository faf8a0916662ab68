"""The paper's analytic controller: walking plan, inverse kinematics, the stopping decisions, the
reaction-force observer and the controller that ties them together.

:mod:`~lipm_push_env.control.gait` plans LIPM walking and re-plans a step (its COG segments and
footholds); :mod:`~lipm_push_env.control.stopping` makes the decision at contact (eqs. 20-30)
and the push-through step (eqs. 31-32); :mod:`~lipm_push_env.control.kinematics` solves the
posture and the arm's Jacobian (eqs. 5-7); :mod:`~lipm_push_env.control.observer` estimates the
hand's force from the joints (the paper's ref. 9); :class:`~lipm_push_env.control.controller.BipedController`
turns a measured state into actuator commands. :mod:`~lipm_push_env.control.identification`
fits what the hand pushes against from the push since contact (spring, damper or Coulomb) and
takes the give-way decision from the fit: the model-based alternative to the controller's
travel threshold (the ``identify`` baseline). It knows nothing of Gymnasium and never steps the
physics; it imports only :mod:`lipm_push_env.core` and :mod:`lipm_push_env.robot`.
"""
