"""The registered versions of the environment: id, entry point, time limit, and what v1 and v2 change.

Kept apart from :mod:`lipm_push_env.envs.env` so that importing the package (which registers them)
does not import MuJoCo: ``lipm-push --help`` stays fast. :mod:`lipm_push_env.envs.env` re-exports
the ids and :data:`MAX_EPISODE_STEPS`.

Every version is :class:`lipm_push_env.envs.env.LipmPushEnv`; ``LipmPush-v1`` and ``LipmPush-v2`` are
registered with the keyword arguments of :data:`V1_KWARGS` and :data:`V2_KWARGS` on top of the
class defaults (which are v0's).
"""

from __future__ import annotations

import dataclasses
import warnings

import gymnasium
from gymnasium.envs.registration import WrapperSpec

ENV_ID = "LipmPush-v0"
ENV_ID_V1 = "LipmPush-v1"
ENV_ID_V2 = "LipmPush-v2"
ENV_ID_V3 = "LipmPush-v3"
MAX_EPISODE_STEPS = 80
"""Registered time limit in env steps of every version: 8 s of simulated time at the default 10 Hz."""
ENTRY_POINT = "lipm_push_env.envs.env:LipmPushEnv"

V1_KWARGS = {
    "task": "v1",
    "randomization": {},
    "scenario_ranges": {"board_weight": 1.0},
    "stall_penalty": 5.0,
}
"""What ``LipmPush-v1`` sets beside the class defaults: its task spec (:data:`~lipm_push_env.envs.tasks.V1`:
the residual at every decision, the task's success rules, the observation of the obstacle's
response), domain randomisation over its default
ranges, and the paper's board among the obstacles. A kwarg given to ``gymnasium.make`` replaces
the entry of the same name (a mapping for ``scenario_ranges`` or ``randomization`` replaces the
whole group, whose unnamed fields take the group's defaults). The stall penalty, half the
collision's, makes stopping where the task asked to walk on cost something, as the task counts it
a failure: without it, a policy that stops in front of everything is safe and costs nothing (a
50k-step PPO pilot without it gave up every viscous box; with it, it kept the analytic level)."""

V2_RANDOMIZATION = {
    "robot_mass_scale_range": (0.85, 1.15),
    "force_noise_std_range_n": (0.0, 0.8),
    "force_bias_range_n": (-3.0, 3.0),
}
"""What v2's randomisation widens beside v1's ranges (:mod:`lipm_push_env.sim.randomize` argues them):
the mass error, the force estimate's white noise at the control rate and its offset."""

V2_PUSH = {"tare": True, "noise_sigmas": 4.0, "persistence_updates": 2, "walk_on_from_stop": True}
"""v2's controller beside the paper's (:class:`~lipm_push_env.core.params.PushParams`): the force
estimate tared while walking free, a contact threshold of 4 measured standard deviations (at least
the fixed 0.5 N) held for two updates, and the walk-on from a stop."""

V2_KWARGS = {
    "task": "v2",
    "randomization": V2_RANDOMIZATION,
    "scenario_ranges": {"board_weight": 1.0},
    "push": V2_PUSH,
    "stall_penalty": 5.0,
}
"""What ``LipmPush-v2`` sets beside the class defaults: its task spec (:data:`~lipm_push_env.envs.tasks.V2`:
the decisions' thresholds in the action, every obstacle's demand from its physics, rules under
which a stopped robot may still walk on), the robot as the paper's was (a force estimate with an
offset and noise, a mass error), the controller a careful team would run on it (the tare, a
noise-aware contact detector, the walk-on from a stop), and v1's board and stall penalty."""

V3_SENSING = {
    "force_drift_range_n_s": (-0.05, 0.05),
    "impact_spike_range_n": (0.0, 4.0),
    "impact_time_constant_range_s": (0.01, 0.04),
}
"""v3's sensing over the episode beside v2's group (:mod:`lipm_push_env.sim.randomize` argues the
ranges): a drift of the estimate's offset after the tare and an impact pulse at the touch."""

V3_KWARGS = {
    "task": "v3",
    "randomization": {**V2_RANDOMIZATION, **V3_SENSING},
    "scenario_ranges": {
        "board_weight": 1.0, "door_weight": 1.0, "person_weight": 1.0, "sticking_box_weight": 1.0, "padded_wall_weight": 1.0,
    },
    "push": {**V2_PUSH, "swing_from_measured_foot": True},
    "gait_command_ranges": {},
    "give_way_scale_max": 32.0,
    "contact_threshold_scale_max": 10.0,
    "stall_penalty": 5.0,
}
"""What ``LipmPush-v3`` sets beside the class defaults: its task spec (:data:`~lipm_push_env.envs.tasks.V3`:
v2's decisions, the gait command observed, a time budget to get past what gives way), the world
the paper names (a door, a person, a sticking box and a padded wall beside v2's four kinds, each
kind one share), walking at a commanded stride and step period drawn per episode over their
argued ranges, v2's sensing with a drift and an impact pulse, and v2's controller swinging from
the measured foot (on v2 that one change removed 5 of the best constant's 10 collisions). The
decision entries span what the tuned controller searches, inside: the give-way threshold
0.16-160 mm (``give_way_scale_max`` 32, v2's 8: 0.6-40 mm; the tuned search's 1-100 mm; v2's tuned
threshold, 50 mm, lay outside v2's box) and the contact threshold a tenth to ten times the
controller's (``contact_threshold_scale_max`` 10, v2's 4; the tuned search's floor 0.2-4 N over
the controller's 0.5 N)."""

VERSIONS = {ENV_ID: {}, ENV_ID_V1: V1_KWARGS, ENV_ID_V2: V2_KWARGS, ENV_ID_V3: V3_KWARGS}
"""Each registered id -> its registration kwargs, oldest first."""
NEWEST_ENV_ID = list(VERSIONS)[-1]
"""The newest registered version: what ``lipm-push train``, ``eval`` and ``bench`` run unless told
``--env-id`` (the older versions are frozen, run by name only)."""

HISTORY = {
    ENV_ID: (
        "first release: residual on k_arm and l_stop over the paper's controller; wall, sliding and viscous "
        "obstacles; 10 Hz env steps over 50 Hz control and 2 ms physics. Frozen (its trajectories are "
        "fingerprinted by ``scripts/env_fingerprint.py``); Gymnasium reports it as superseded when made."
    ),
    ENV_ID_V1: (
        "the residual at every decision, the response observation, the task's success rules with the "
        '"stalled" outcome and ``is_safe``, the board, domain randomisation of the robot\'s physics and '
        "sensing, a stall penalty. Gymnasium reports it as superseded when made."
    ),
    ENV_ID_V2: (
        "the robot as the paper's was (a force estimate with an offset of up to 3 N and noise to 0.8 N, a mass "
        "error of 15%), the controller a careful team would run on it (the tare, a noise-aware contact "
        "detector, the walk-on from a stop), two more action entries that scale the give-way and contact "
        "thresholds, those thresholds and the tared force in the observation, every obstacle's demand from its "
        "physics, rules under which a stopped robot may still walk on."
    ),
    ENV_ID_V3: (
        "the world the paper names: a hinged door with a closer and maybe a latch, a person who holds, steps back or "
        "walks away, a box that sticks before it slides and a padded wall, beside v2's four kinds; walking at a "
        "commanded stride (0.06-0.14 m) and step period (0.7-1.3 s), observed; a time budget to get past what gives "
        "way (the \"late\" outcome and its penalty); a drift of the force estimate and an impact pulse at the touch; "
        "the swing from the measured foot."
    ),
}
"""Each registered id -> what it brought over the one before: the env's Version History (the
docstring lists them newest first; a version missing here fails at import)."""


TIME_LIMIT_KWARG = "time_limit_steps"
"""The env's own time limit, the kwarg that :func:`one_time_limit` keeps equal to ``max_episode_steps``."""


def one_time_limit(env: gymnasium.Env) -> gymnasium.Env:
    """``env`` as ``gymnasium.make`` built it, with one time limit: Gymnasium's ``TimeLimit``
    (``max_episode_steps``) and the env's own ``time_limit_steps``, at which the task rules judge
    the episode, agree.

    Whichever of the two the user gave sets the other: ``max_episode_steps=40`` makes the env
    judge at step 40, ``time_limit_steps=40`` re-wraps the env in a ``TimeLimit`` of 40 (so
    ``env.spec.max_episode_steps`` says 40). Both given and different (``max_episode_steps`` other
    than the registered :data:`MAX_EPISODE_STEPS`) is a ValueError naming both. With
    ``max_episode_steps=-1`` (no ``TimeLimit``) the env keeps its own limit. Where the env follows
    ``max_episode_steps``, the unwrapped env's ``spec.kwargs`` holds the limit as ``time_limit_steps``,
    so ``gymnasium.make(env.spec)`` makes the same env. Every registration names it as its
    additional wrapper (:data:`ONE_TIME_LIMIT`), which ``gymnasium.make`` applies right after the
    ``TimeLimit``; a function, it adds no layer of its own.
    """
    if not isinstance(env, gymnasium.wrappers.TimeLimit):
        return env
    # The wrapper's own limit: its spec property would cache the env's spec before it is updated below.
    base, made = env.unwrapped, env._max_episode_steps
    given = base.spec.kwargs.get(TIME_LIMIT_KWARG)
    if given is None or given == made:
        steps = made
    elif made == MAX_EPISODE_STEPS:
        steps = given
    else:
        raise ValueError(
            f"{TIME_LIMIT_KWARG}={given!r} and max_episode_steps={made!r} disagree: give one of them "
            f"(max_episode_steps, Gymnasium's time limit, is the env's too), or the same value to both"
        )
    if steps != base.episode.time_limit_steps:
        base.follow_time_limit(steps)
        base.spec = dataclasses.replace(base.spec, kwargs={**base.spec.kwargs, TIME_LIMIT_KWARG: steps})
    return env if steps == made else gymnasium.wrappers.TimeLimit(env.env, steps)


ONE_TIME_LIMIT = WrapperSpec("one_time_limit", entry_point=f"{__name__}:one_time_limit", kwargs={})
"""The registrations' additional wrapper: :func:`one_time_limit`."""


def register() -> None:
    """Register every id of :data:`VERSIONS` with Gymnasium (done on importing the package; again, a no-op)."""
    for env_id, kwargs in VERSIONS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(
                id=env_id, entry_point=ENTRY_POINT, max_episode_steps=MAX_EPISODE_STEPS, kwargs=kwargs,
                additional_wrappers=(ONE_TIME_LIMIT,),
            )


def make(env_id: str, **kwargs):
    """``gymnasium.make`` for the project's own runs: without Gymnasium's notice that v0 and v1 have
    been superseded (a user's ``gymnasium.make("LipmPush-v0")`` still shows it)."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=r".*LipmPush-v[012] is out of date", category=DeprecationWarning)
        return gymnasium.make(env_id, **kwargs)
