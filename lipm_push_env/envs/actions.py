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
        (k_low, k_high), (l_low, l_high) = params.direct_k_arm_range_n_m, params.direct_l_stop_range_m
        return Residual(
            k_arm_n_m=math.sqrt(k_low * k_high) * (k_high / k_low) ** (0.5 * a0),
            l_stop_m=0.5 * (l_low + l_high) + 0.5 * a1 * (l_high - l_low),
        )
