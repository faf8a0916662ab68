"""The reward: its terms' weights and the terms of one env step (each reported in ``info``).

The reward of a step is the sum of :data:`REWARD_TERMS` (see ``Rewards`` in the env's docstring):
a terminal bonus or penalty by outcome, the ZMP margin's shaping, the action's magnitude, and the
gap of a stop. The weights (:class:`RewardParams`, the env kwargs of :data:`REWARD_KWARGS`) change
neither the dynamics nor the observation nor the outcome.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from lipm_push_env.core.params import Params, bounded

from .outcomes import COLLIDED, FELL, LATE, MUST_STOP, STALLED, STOPPED, TIMEOUT, StepFacts


@dataclasses.dataclass(frozen=True)
class RewardParams(Params):
    """Weights of the reward terms (see ``Rewards``)."""

    success_reward: float = bounded(10.0, ge=0, doc="terminal reward of a success (stopped or pushed through)")
    collision_penalty: float = bounded(10.0, ge=0, doc="terminal penalty when a robot geom other than the hands touches the obstacle")
    fall_penalty: float = bounded(10.0, ge=0, doc="terminal penalty of a fall")
    zmp_margin_weight: float = bounded(0.02, ge=0, doc="per-step weight of the ZMP-margin shaping term")
    zmp_margin_scale_m: float = bounded(0.05, gt=0, doc="ZMP margin that earns the full shaping term [m]")
    ctrl_cost_weight: float = bounded(0.01, ge=0, doc="per-step weight of the action-magnitude penalty |a|^2")
    gap_weight: float = bounded(10.0, ge=0, doc="weight of the terminal gap term of a stop, per metre off the target gap [1/m]")
    gap_target_m: float = bounded(0.05, ge=0, doc="target distance from the front surface to the obstacle at a stop [m]")
    stall_penalty: float = bounded(0.0, ge=0, doc="terminal penalty of a stall (stopped where that is no success: a task failure, if a safe one)")
    timeout_penalty: float = bounded(
        0.0, ge=0, doc="penalty on the step that reaches the time limit with no other outcome (no success: a task failure, if a safe one)"
    )


REWARD_KWARGS = tuple(f.name for f in dataclasses.fields(RewardParams))
"""The env kwargs that weigh the reward's terms and nothing else: the dynamics, the observation and
the outcome (success, safety) do not depend on them, so a policy trained under other weights plays
the same task."""

REWARD_TERMS = (
    "reward_success", "reward_collision", "reward_fall", "reward_zmp", "reward_ctrl", "reward_gap", "reward_stall", "reward_timeout",
)
"""The reward's terms, each in ``info``; the reward is their sum."""


def reward_terms(
    outcome: str | None, success: bool, zmp_margin_m: float, action: np.ndarray, gap_m: float, weights: RewardParams,
    facts: StepFacts | None = None,
) -> dict[str, float]:
    """Each term of :data:`REWARD_TERMS` for one step (see ``Rewards`` in :class:`~lipm_push_env.envs.env.LipmPushEnv`);
    the step's ``facts`` are for rewards that read them (:class:`LateRewardTerms`), not these terms."""
    margin = zmp_margin_m if math.isfinite(zmp_margin_m) else -math.inf
    shaped = min(max(margin / weights.zmp_margin_scale_m, -1.0), 1.0)
    return {
        "reward_success": weights.success_reward if success else 0.0,
        "reward_collision": -weights.collision_penalty if outcome == COLLIDED else 0.0,
        "reward_fall": -weights.fall_penalty if outcome == FELL else 0.0,
        "reward_zmp": weights.zmp_margin_weight * shaped,
        "reward_ctrl": -weights.ctrl_cost_weight * float(np.dot(action, action)),
        "reward_gap": -weights.gap_weight * abs(gap_m - weights.gap_target_m) if outcome == STOPPED else 0.0,
        "reward_stall": -weights.stall_penalty if outcome == STALLED and not success else 0.0,  # a person's (v3) is one
        "reward_timeout": -weights.timeout_penalty if outcome == TIMEOUT else 0.0,
    }


@dataclasses.dataclass(frozen=True)
class LateRewardTerms:
    """The reward of the ``"budget"`` rules (:class:`~lipm_push_env.envs.outcomes.BudgetRules`, the
    v3's; a TaskSpec's ``reward``): :func:`reward_terms` (v0-v2's terms, unchanged) and two
    terms that value getting past early:

    - ``reward_pending``: ``-pending_cost`` on every step after the contact, in front of an
      obstacle that gives way (demand not "stop"), on which the controller is not walking on
      behind it (``facts.pushing_through``) and the episode goes on: the price of a deferred
      give-way decision, one of 0.05 a step (0.1 s), above the ZMP shaping's 0.02 a step so that it
      is felt, and 1.5 for the 3 s that v2's best constant defers a viscous box by.
    - ``reward_late``: ``-late_penalty`` on the step that ends the episode as "late": 5, v2's stall
      penalty, as a late robot is a safe task failure as a stalled one is.

    A learner then prefers the walk-on in budget (+10) to a late one (at most
    ``-(late_penalty + pending_cost x 80 steps) = -9``), and a late one to a collision or fall
    (-10): ``late_penalty + pending_cost x time_limit_steps`` stays below the collision penalty,
    so no pending time makes a collision the better ending.
    """

    pending_cost: float = 0.05
    late_penalty: float = 5.0

    def __post_init__(self) -> None:
        for name in ("pending_cost", "late_penalty"):
            if getattr(self, name) < 0:
                raise ValueError(f"LateRewardTerms.{name} must be >= 0, got {getattr(self, name)!r}")

    def __call__(
        self, outcome: str | None, success: bool, zmp_margin_m: float, action: np.ndarray, gap_m: float, weights: RewardParams,
        facts: StepFacts | None = None,
    ) -> dict[str, float]:
        if facts is None:
            raise ValueError("LateRewardTerms needs the step's facts (the env passes them)")
        terms = reward_terms(outcome, success, zmp_margin_m, action, gap_m, weights)
        pending = facts.contact and facts.demand != MUST_STOP and not facts.pushing_through and outcome is None
        terms["reward_pending"] = -self.pending_cost if pending else 0.0
        terms["reward_late"] = -self.late_penalty if outcome == LATE else 0.0
        return terms
