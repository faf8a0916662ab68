"""The fixed rules a control engineer brings, as policies of the evaluation: each one's settings
shipped as a small JSON file the evaluation reads.

==============  ==================================================================================
``constant``    one action in every step of every episode, the best over the whole action box on
                training seeds (:mod:`lipm_push_env.experiments.constant`'s grid, or
                :mod:`lipm_push_env.experiments.tuning`'s search)
``tuned``       the analytic controller with its own thresholds and gains tuned on training seeds
                (:class:`~lipm_push_env.core.params.PushParams` fields) and a constant residual
                beside them: the best fixed rule (:mod:`lipm_push_env.experiments.tuning`)
``identify``    online identification of the obstacle from the push's response after contact, and
                the give-way decision from the fit by rule (:class:`IdentifyPolicy`)
``identify_``   ``identify`` exciting the speed: k_arm's entry swung until the first decision
``excite``      (:func:`identify_excite_policy`)
``oracle``      told the obstacle's kind and what its physics demands (privileged: the robot cannot
                know either), it plays the best constant of that class of obstacles on training
                seeds; a ceiling, not a baseline a robot could run
``privileged``  told what the obstacle demands from its model and parameters (privileged), it
                takes the give-way decision by rule (:func:`privileged_policy`); a ceiling too
==============  ==================================================================================

The shipped files live in ``lipm_push_env/policies/`` (:data:`SHIPPED`); a missing one is a
ValueError that names the command that makes it.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from importlib.resources import files
from pathlib import Path
from typing import Any

import numpy as np

from lipm_push_env.control.identification import GIVE_WAY, UNDECIDED, ObstacleIdentifier
from lipm_push_env.envs.outcomes import MUST_WALK_ON
from lipm_push_env.envs.registration import ENV_ID_V1, ENV_ID_V2, ENV_ID_V3

SHIPPED = {
    "constant": {ENV_ID_V1: "policies/constant-v1.json", ENV_ID_V2: "policies/constant-v2.json", ENV_ID_V3: "policies/constant-v3.json"},
    "tuned": {ENV_ID_V2: "policies/tuned-v2.json", ENV_ID_V3: "policies/tuned-v3.json"},
    "oracle": {ENV_ID_V2: "policies/oracle-v2.json", ENV_ID_V3: "policies/oracle-v3.json"},
}
"""Each baseline -> {env id -> its shipped file, relative to the package}."""
MAKES = {
    "constant": "lipm-push constant --env-id {env_id} --ship (or lipm-push tune --baseline constant --env-id {env_id} --ship)",
    "tuned": "lipm-push tune --baseline tuned --env-id {env_id} --ship",
    "oracle": "lipm-push constant --env-id {env_id} --ship-oracle",
}
"""The command that makes each baseline's file."""


def shipped_path(baseline: str, env_id: str) -> Path:
    """Where the package keeps ``baseline``'s file for ``env_id`` (in a source checkout: the file to commit)."""
    if baseline not in SHIPPED or env_id not in SHIPPED[baseline]:
        known = {name: sorted(by_env) for name, by_env in SHIPPED.items()}
        raise ValueError(f"no {baseline} baseline is shipped for {env_id} (shipped: {known})")
    return Path(str(files("lipm_push_env") / SHIPPED[baseline][env_id]))


def is_shipped(baseline: str, env_id: str) -> bool:
    """Whether ``baseline``'s file exists for ``env_id``."""
    return env_id in SHIPPED.get(baseline, {}) and shipped_path(baseline, env_id).is_file()


def shipped(baseline: str, env_id: str) -> dict[str, Any]:
    """The contents of ``baseline``'s shipped file for ``env_id``."""
    path = shipped_path(baseline, env_id)
    if not path.is_file():
        raise ValueError(f"{path} is missing: run '{MAKES[baseline].format(env_id=env_id)}' to make it")
    return json.loads(path.read_text(encoding="utf-8"))


def constant_policy(action: Sequence[float], size: int) -> Callable[[np.ndarray], np.ndarray]:
    """The policy that plays ``action``, ``size`` numbers in [-1, 1], whatever it observes."""
    played = np.asarray(action, dtype=np.float32)
    if played.shape != (size,) or not np.all(np.abs(played) <= 1.0):
        raise ValueError(f"a constant action must be {size} numbers in [-1, 1], got {list(action)!r}")
    return lambda obs: played


def action_file(path: str | Path, option: str) -> list[float]:
    """The action of a constant.json or tune.json given as ``option`` (a command's flag, for the
    error): ValueError naming the file where it cannot be read or holds no action."""
    try:
        found = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as error:
        raise ValueError(f"{option} {path}: {error}") from error
    if not isinstance(found, dict) or "action" not in found:
        raise ValueError(f"{option} {path} holds no action (a constant.json or tune.json has one)")
    return [float(a) for a in found["action"]]


def with_push(env_id: str, env_kwargs: Mapping[str, Any], push: Mapping[str, Any]) -> dict[str, Any]:
    """``env_kwargs`` with the ``push`` fields set: the registered ``push`` group (or the one in
    ``env_kwargs``) updated with them."""
    import gymnasium as gym

    base = dict(env_kwargs.get("push", gym.spec(env_id).kwargs.get("push")) or {})
    return {**env_kwargs, "push": {**base, **push}}


def tuned_env_kwargs(env_id: str, env_kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """``env_kwargs`` with the tuned baseline's controller settings (:func:`with_push`)."""
    return with_push(env_id, env_kwargs, shipped("tuned", env_id)["push"])


def oracle_policy(env, env_id: str) -> Callable[[np.ndarray], np.ndarray]:
    """The oracle: the best training constant of the episode's (kind, demand) class, read from the
    env's scenario and demand once it is reset (privileged). A class the training scenarios did
    not hold (an "either" class is rare: the obstacle sits between the demands' bounds) gets its
    kind's best constant."""
    oracle = shipped("oracle", env_id)
    table, by_kind = oracle["by_class"], oracle.get("by_kind", {})
    unwrapped = env.unwrapped

    def act(obs: np.ndarray) -> np.ndarray:
        kind = unwrapped.scenario.obstacle_kind
        name = f"{kind}/{unwrapped.demand}"
        best = table.get(name) or by_kind.get(kind)
        if best is None:
            raise ValueError(f"the oracle has no action for obstacle class {name!r} nor kind {kind!r} (has {sorted(table)})")
        return np.asarray(best["action"], dtype=np.float32)

    return act


PRIVILEGED_GIVE_WAY_M = 0.000625
"""The privileged controller's give-way threshold where the obstacle must be walked on: v2's
smallest (5 mm / 8), one that a hand's impact and the noise do not reach but any give-way does [m]."""


def give_way_entry(unwrapped, threshold_m: float = PRIVILEGED_GIVE_WAY_M) -> float:
    """The give-way entry (a2) that sets the threshold to ``threshold_m`` in this env's action
    box, or its end (-1, +1) where the box does not reach it: -1 exactly in v2's box
    (5 mm / 8), -0.6 in v3's (5 mm / 32 ** 0.6)."""
    base_m, scale_max = unwrapped.push.obstacle_motion_threshold_m, unwrapped.action_params.give_way_scale_max
    if threshold_m <= base_m / scale_max * (1.0 + 1e-9):
        return -1.0
    return float(min(np.log(threshold_m / base_m) / np.log(scale_max), 1.0))


def privileged_policy(env) -> Callable[[np.ndarray], np.ndarray]:
    """The privileged controller: told what the obstacle demands, from its model and parameters
    (``env.unwrapped.demand``, read at every step once the env is reset: the robot cannot know
    it), it decides by rule: give way at the first sign of it (the give-way threshold at
    :data:`PRIVILEGED_GIVE_WAY_M`) where the obstacle must be walked on; never give way (the
    threshold at its largest, +1: the decision held back, waiting costs a stopped robot time, not
    the episode) where it must be stopped for, may be, or is a person: stopping in time is always
    a success there. The arm's gain, the stopping step and the contact threshold stay the
    controller's (0). v2's action (four entries) only."""
    if env.action_space.shape != (4,):
        raise ValueError(f"the privileged policy takes v2's action (4 entries), got shape {env.action_space.shape}")
    unwrapped = env.unwrapped
    give_way, hold = (np.array([0.0, 0.0, scale, 0.0], dtype=np.float32) for scale in (give_way_entry(unwrapped), 1.0))
    return lambda obs: give_way if unwrapped.demand == MUST_WALK_ON else hold


EXCITE_K_ARM = 0.3
"""``identify_excite``'s swing of the k_arm entry until its first decision: k_arm times 2 ** +-0.3
(+-23%), so the push, and the speed at which a yielding obstacle moves, swing about the walk's."""
EXCITE_PERIOD_S = 0.6
"""The swing's period: three env steps each way, shorter than the contact step [s]."""


class IdentifyPolicy:
    """The model-based engineer's rule: after contact, identify what the hand pushes against from
    the push's response (:class:`~lipm_push_env.control.identification.ObstacleIdentifier`: least
    squares of the tared force on the hand's travel and speed, spring, damper or Coulomb), and take
    the give-way decision from the fit: give way at once where
    the fit says the obstacle yields under a push the arms can keep up at the walking speed, else
    hold the decision back (at its largest: waiting costs a stopped robot time, not the episode);
    "at once" is v2's smallest threshold in any version's box (:func:`give_way_entry`).
    Once it has decided to give way, it keeps to it. It reads only the observation (the entries a
    robot has: the tared force, the measured noise, the hand's travel and speed) and the robot's
    own f_max and walking speed (the episode's commanded gait, read at each decision: the policy is
    made before the reset that draws it). v2's action only.
    """

    def __init__(self, env, excite_k_arm: float = 0.0, excite_period_s: float = EXCITE_PERIOD_S) -> None:
        unwrapped = env.unwrapped
        names = [entry.name for entry in unwrapped.task.observation.entries]
        needed = ("contact", "push_force_tared_n", "force_noise_n", "hand_travel_m", "hand_speed_m_s")
        missing = [name for name in needed if name not in names]
        if missing or env.action_space.shape != (4,):
            raise ValueError(f"the identify policy needs v2's observation and action (missing entries {missing})")
        self._index = {name: names.index(name) for name in needed}
        self._f_max_n = unwrapped.push.f_max_n
        self._unwrapped = unwrapped
        self._identifier = ObstacleIdentifier()
        self._gave_way = False
        self._at_once = give_way_entry(unwrapped)
        if not 0.0 <= excite_k_arm <= 1.0 or excite_period_s <= 0:
            raise ValueError(f"excite_k_arm must be in [0, 1] and excite_period_s > 0, got {excite_k_arm!r}, {excite_period_s!r}")
        self._excite = (excite_k_arm, excite_period_s)
        self._undecided = True
        self.decisions: list = []
        """Each step's decision after contact (for reports)."""

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        i = self._index
        if obs[i["contact"]] < 0.5:
            return np.zeros(4, dtype=np.float32)
        if not self._gave_way:
            self._identifier.add(float(obs[i["push_force_tared_n"]]), float(obs[i["hand_travel_m"]]), float(obs[i["hand_speed_m_s"]]))
            speed = self._unwrapped.gait.walking_speed_m_s
            decision = self._identifier.decision(float(obs[i["force_noise_n"]]), self._f_max_n, speed)
            self.decisions.append(decision)
            self._gave_way = decision.action == GIVE_WAY
            self._undecided = self._undecided and decision.action == UNDECIDED
        amplitude, period = self._excite
        a0 = 0.0
        if amplitude > 0 and self._undecided:  # swing the arm's gain, and with it the hand's speed, until it decides
            a0 = amplitude * math.sin(2.0 * math.pi * self._unwrapped.time_since_contact_s / period)
        return np.array([a0, 0.0, self._at_once if self._gave_way else 1.0, 0.0], dtype=np.float32)


def identify_policy(env) -> Callable[[np.ndarray], np.ndarray]:
    """A fresh :class:`IdentifyPolicy` for one episode of ``env``."""
    return IdentifyPolicy(env)


def identify_excite_policy(env) -> Callable[[np.ndarray], np.ndarray]:
    """:class:`IdentifyPolicy` exciting the speed: until its first decision it swings k_arm's
    entry by :data:`EXCITE_K_ARM` over :data:`EXCITE_PERIOD_S`, so the hand's speed varies and
    the fits can tell a damper (``c v``) from Coulomb friction (``F0``), whose regressors a steady
    speed makes proportional."""
    return IdentifyPolicy(env, excite_k_arm=EXCITE_K_ARM)
