"""What the agent's action does: each task version's mapping of an action in [-1, 1]^n onto the
controller's :class:`~lipm_push_env.core.params.Residual`.

An :class:`ActionMapping` names its entries and turns a checked action into a residual. A zero
action of a residual mapping (:class:`ResidualActions`) is ``Residual()`` exactly, the paper's
controller; :class:`DirectActions` is the ablation of the residual structure (the action sets
k_arm and l_stop themselves). An action of the wrong shape, with NaN or infinity, or outside
[-1, 1] raises ValueError: a bug in the agent, not something to clip away silently
(stable-baselines3 clips its actions to the space before stepping).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, ClassVar

import numpy as np

from lipm_push_env.core.params import RangeParams, Residual, bounded

ACTION_MODES = ("residual", "direct")
"""The env's ``action_mode`` choices: the residual of the task version, or its direct ablation."""


@dataclasses.dataclass(frozen=True)
class ActionParams(RangeParams):
    """How the action's entries map onto the residual (see ``Action Space`` in the env's docstring)."""

    k_arm_scale_max: float = bounded(2.0, gt=1, doc="a0 = +1 multiplies k_arm by this, a0 = -1 divides it by this (k_arm_scale = k_arm_scale_max ** a0)")
    l_stop_shift_max_m: float = bounded(0.05, gt=0, doc="a1 = +-1 shifts l_stop by +- this [m]")
    direct_k_arm_range_n_m: tuple[float, float] = bounded((15.0, 1500.0), gt=0, doc="action_mode='direct': (low, high) k_arm that a0 = -1 and +1 set, geometrically between: f_max reached after 1 m to 1 cm of COG travel [N/m]")
    direct_l_stop_range_m: tuple[float, float] = bounded((-0.05, 0.35), doc="action_mode='direct': (low, high) distance of each foothold after contact ahead of the COG at touch-down that a1 = -1 and +1 set, linearly between: from just behind the COG to a long step [m]")
    give_way_scale_max: float = bounded(8.0, gt=1, doc="v2: a2 = +1 multiplies the give-way threshold by this, a2 = -1 divides it by this (give_way_scale = give_way_scale_max ** a2): 5 mm becomes 0.6-40 mm")
    contact_threshold_scale_max: float = bounded(4.0, gt=1, doc="v2: a3 = +1 multiplies the contact threshold by this, a3 = -1 divides it by this (contact_threshold_scale = contact_threshold_scale_max ** a3)")
    direct_give_way_range_m: tuple[float, float] = bounded((0.001, 0.1), gt=0, doc="v2, action_mode='direct': (low, high) give-way threshold that a2 = -1 and +1 set, geometrically between [m]")
    direct_contact_threshold_range_n: tuple[float, float] = bounded((0.25, 8.0), gt=0, doc="v2, action_mode='direct': (low, high) contact threshold that a3 = -1 and +1 set, geometrically between [N]")


@dataclasses.dataclass(frozen=True)
class ActionEntry:
    """One entry of an action vector: its name and what it does."""

    name: str
    doc: str


@dataclasses.dataclass(frozen=True)
class ActionMapping:
    """An action space's entries and their mapping onto a residual (stateless: two of one class are equal)."""

    entries: ClassVar[tuple[ActionEntry, ...]] = ()

    @property
    def size(self) -> int:
        """The action's length."""
        return len(self.entries)

    def checked(self, action: Any) -> list[float]:
        """The action's entries as floats, or ValueError naming what is wrong with it."""
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (self.size,):
            names = ", ".join(e.name for e in self.entries)
            raise ValueError(f"action must have shape ({self.size},) ({names}), got shape {a.shape}")
        values = a.tolist()
        for v in values:
            if not math.isfinite(v):
                raise ValueError(f"action must be finite, got {values}")
            if abs(v) > 1.0:
                raise ValueError(f"action must lie in [-1, 1] in each entry, got {values}")
        return values

    def residual(self, action: Any, params: ActionParams) -> Residual:
        """The residual of an action (checked first)."""
        raise NotImplementedError


class ResidualActions(ActionMapping):
    """Corrections to the analytic k_arm and l_stop: ``k_arm_scale = k_arm_scale_max ** a0``,
    ``l_stop_shift_m = a1 * l_stop_shift_max_m``.

    The scale is exponential so that it is never negative and symmetric in log space (a0 = -1 and
    +1 divide and multiply by the same factor); a zero action gives ``Residual()`` exactly.
    """

    entries = (
        ActionEntry("k_arm_scale", "``k_arm_scale = k_arm_scale_max ** a0`` (default in [1/2, 2], never negative)"),
        ActionEntry("l_stop_shift", "``l_stop_shift_m = a1 * l_stop_shift_max_m`` (default +-0.05 m)"),
    )

    def residual(self, action: Any, params: ActionParams) -> Residual:
        a0, a1 = self.checked(action)
        return Residual(k_arm_scale=params.k_arm_scale_max**a0, l_stop_shift_m=a1 * params.l_stop_shift_max_m)


def _geometric(value_range: tuple[float, float], a: float) -> float:
    """The value a in [-1, 1] sets geometrically over ``(low, high)``: their geometric mean at 0."""
    low, high = value_range
    return math.sqrt(low * high) * (high / low) ** (0.5 * a)


class DirectActions(ActionMapping):
    """The action sets k_arm and l_stop themselves: k_arm geometrically over
    ``direct_k_arm_range_n_m``, the foothold distance linearly over ``direct_l_stop_range_m``
    (a = 0 at their geometric and arithmetic middle: not the paper's controller)."""

    entries = (
        ActionEntry("k_arm", "k_arm geometrically over ``direct_k_arm_range_n_m``"),
        ActionEntry("l_stop", "every foothold after contact, ahead of the COG at touch-down, linearly over ``direct_l_stop_range_m``"),
    )

    def residual(self, action: Any, params: ActionParams) -> Residual:
        a0, a1 = self.checked(action)
        return Residual(k_arm_n_m=_geometric(params.direct_k_arm_range_n_m, a0), l_stop_m=_linear(params.direct_l_stop_range_m, a1))


def _linear(value_range: tuple[float, float], a: float) -> float:
    """The value a in [-1, 1] sets linearly over ``(low, high)``: their middle at 0."""
    low, high = value_range
    return 0.5 * (low + high) + 0.5 * a * (high - low)


class DecisionActions(ActionMapping):
    """v2's residual: :class:`ResidualActions`' two corrections, and the scales of the controller's
    two decisions' thresholds, ``give_way_scale = give_way_scale_max ** a2`` (the hand's travel
    past the touch that shows the obstacle gives way) and ``contact_threshold_scale =
    contact_threshold_scale_max ** a3`` (the contact detector's). All of them act at every
    decision; a zero action gives ``Residual()`` exactly."""

    entries = (
        *ResidualActions.entries,
        ActionEntry("give_way_scale", "``give_way_scale = give_way_scale_max ** a2`` (default in [1/8, 8])"),
        ActionEntry("contact_threshold_scale", "``contact_threshold_scale = contact_threshold_scale_max ** a3`` (default in [1/4, 4])"),
    )

    def residual(self, action: Any, params: ActionParams) -> Residual:
        a0, a1, a2, a3 = self.checked(action)
        return Residual(
            k_arm_scale=params.k_arm_scale_max**a0, l_stop_shift_m=a1 * params.l_stop_shift_max_m,
            give_way_scale=params.give_way_scale_max**a2, contact_threshold_scale=params.contact_threshold_scale_max**a3,
        )


class DirectDecisionActions(ActionMapping):
    """v2's direct ablation: :class:`DirectActions`' k_arm and l_stop, and both thresholds set
    geometrically over ``direct_give_way_range_m`` and ``direct_contact_threshold_range_n``."""

    entries = (
        *DirectActions.entries,
        ActionEntry("give_way_threshold", "the give-way threshold geometrically over ``direct_give_way_range_m``"),
        ActionEntry("contact_threshold", "the contact threshold geometrically over ``direct_contact_threshold_range_n``"),
    )

    def residual(self, action: Any, params: ActionParams) -> Residual:
        a0, a1, a2, a3 = self.checked(action)
        return Residual(
            k_arm_n_m=_geometric(params.direct_k_arm_range_n_m, a0), l_stop_m=_linear(params.direct_l_stop_range_m, a1),
            give_way_threshold_m=_geometric(params.direct_give_way_range_m, a2),
            contact_threshold_n=_geometric(params.direct_contact_threshold_range_n, a3),
        )
