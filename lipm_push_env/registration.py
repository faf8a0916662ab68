"""The registered versions of the environment: id, entry point, time limit.

Kept apart from :mod:`lipm_push_env.env` so that importing the package (which registers them)
does not import MuJoCo: ``lipm-push --help`` stays fast. :mod:`lipm_push_env.env` re-exports
:data:`ENV_ID` and :data:`MAX_EPISODE_STEPS`.
"""

from __future__ import annotations

import gymnasium

ENV_ID = "LipmPush-v0"
MAX_EPISODE_STEPS = 80
"""Registered time limit in env steps: 8 s of simulated time at the default 10 Hz."""
ENTRY_POINT = "lipm_push_env.env:LipmPushEnv"


def register() -> None:
    """Register :data:`ENV_ID` with Gymnasium (done on importing the package; a second call is a no-op)."""
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point=ENTRY_POINT, max_episode_steps=MAX_EPISODE_STEPS)
