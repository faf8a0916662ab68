"""Contact-aware humanoid stopping with arm force: the paper's LIPM push controller, a MuJoCo biped
and the Gymnasium environment of residual learning on top of it.

Importing the package registers ``LipmPush-v0`` and ``LipmPush-v1`` with Gymnasium
(:mod:`lipm_push_env.envs.registration`) without importing MuJoCo;
``gymnasium.make("lipm_push_env:LipmPush-v1")`` imports the package first, so it needs no import
of its own. The names users reach for are importable from here and load their layer on first use:

- :class:`~.LipmPushEnv` (the environment), :class:`~.Scenario` (the obstacle of an episode, the
  reset options ``obstacle_kind``, ``obstacle_mass_kg``, ...) and :class:`~.ScenarioRanges`;
- :class:`~.Perturbation` and :class:`~.RandomizationRanges` (the robot's physics and sensing);
- :class:`~.BipedController` (the analytic controller) and :class:`~.Residual` (its corrections);
- :class:`~.Simulation` (the control loop that owns the MuJoCo data).

The layers, from the bottom (each imports only those below it; ``tests/test_imports.py`` checks):
:mod:`~lipm_push_env.core` (the paper's mathematics and the parameter sets),
:mod:`~lipm_push_env.robot` (the MJCF biped), :mod:`~lipm_push_env.control` (the analytic
controller), :mod:`~lipm_push_env.sim` (the loop, sensing, randomisation, rendering),
:mod:`~lipm_push_env.envs` (the Gymnasium environment and its task versions),
:mod:`~lipm_push_env.experiments` (evaluation, training, studies, the paper's reproduction) and
:mod:`lipm_push_env.cli` on top.
"""

from __future__ import annotations

import importlib
from typing import Any

from .envs.registration import register

__version__ = "0.1.0"

PUBLIC = {
    "LipmPushEnv": "lipm_push_env.envs.env",
    "Scenario": "lipm_push_env.envs.scenarios",
    "ScenarioRanges": "lipm_push_env.envs.scenarios",
    "Perturbation": "lipm_push_env.sim.randomize",
    "RandomizationRanges": "lipm_push_env.sim.randomize",
    "BipedController": "lipm_push_env.control.controller",
    "Residual": "lipm_push_env.core.params",
    "Simulation": "lipm_push_env.sim.simulation",
}
"""Public name -> the module that defines it (imported on first access: PEP 562)."""

__all__ = ["register", "__version__", *PUBLIC]


def __getattr__(name: str) -> Any:
    if name in PUBLIC:
        value = getattr(importlib.import_module(PUBLIC[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'lipm_push_env' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *PUBLIC})


register()
