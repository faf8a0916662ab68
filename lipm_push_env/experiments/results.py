"""What one evaluation episode gave: :class:`EpisodeResult`, the keys of its trajectory, its record.

The episode function (:mod:`lipm_push_env.experiments.episodes`) makes these, the runner
(:mod:`lipm_push_env.experiments.evaluation`) stores them, the statistics (:mod:`lipm_push_env.experiments.stats`) and
the report (:mod:`lipm_push_env.experiments.report`) read them.
"""

from __future__ import annotations

import dataclasses
import numbers
import re
from collections.abc import Mapping
from typing import Any

import numpy as np

from lipm_push_env.core.params import Params, bounded
from lipm_push_env.envs.outcomes import OUTCOMES, REQUIREMENTS, is_safe
from lipm_push_env.envs.scenarios import SCENARIO_KEYS, Scenario

UNASSIGNED_ID = -1

TRAJECTORY_SERIES = {
    "t_s": "time since the episode's start [s]; every other series is sampled at these times",
    "cog_x_m": "COG x in the stance ankle's frame (the paper's Sigma_s) [m]",
    "cog_v_m_s": "COG x velocity [m/s]",
    "base_x_m": "world x of the base (pelvis) [m]",
    "obstacle_x_m": "world x of the obstacle's rear face [m]",
    "push_force_est_n": "arm push force estimated by the reaction-force observer [N]",
    "push_force_true_n": "arm push force measured by the simulator's contact [N]",
    "hand_x_base_m": "arm tip x in the base frame (the paper's Sigma_b) [m]",
    "hand_z_base_m": "arm tip z in the base frame [m]",
    "zmp_x_m": "world x of the ZMP [m]",
    "support_min_m": "rear end of the soles in contact, world x [m]",
    "support_max_m": "front end of the soles in contact, world x [m]",
    "orbital_energy": "orbital energy per unit mass, E (eq. 13) before contact, E_f (eq. 24) after [J/kg]",
}
"""Time series a trajectory may hold, each a 1-D array as long as ``t_s``."""

TRAJECTORY_CONSTANTS = {
    "contact_time_s": "time of the first contact of the hand with the obstacle [s]",
    "cog_height_m": "z_b of the LIPM (eq. 10) [m]; with it the phase plane shows level sets of eq. 13",
    "arm_stiffness_n_m": "k seen at the COG after contact (eq. 21) [N/m]; with the two below, level sets of eq. 24",
    "robot_mass_kg": "the robot's total mass m [kg]",
    "contact_cog_x_m": "x_c, the COG in the stance ankle's frame at contact [m]",
}
"""Scalars a trajectory may hold (0-d arrays or plain floats)."""

POLICY_NAME = re.compile(r"[A-Za-z0-9_.-]+")
"""What a policy name may hold: letters, digits, '_', '.', '-' (it is part of its trajectory files' names)."""


def _validated_trajectory(trajectory: Mapping[str, Any] | None) -> dict[str, np.ndarray] | None:
    if trajectory is None:
        return None
    if not isinstance(trajectory, Mapping):
        raise ValueError(f"EpisodeResult.trajectory must be a mapping of arrays or None, got {type(trajectory).__name__}")
    unknown = sorted(set(trajectory) - set(TRAJECTORY_SERIES) - set(TRAJECTORY_CONSTANTS))
    if unknown:
        raise ValueError(
            f"EpisodeResult.trajectory has unknown key(s) {unknown}; the series are {list(TRAJECTORY_SERIES)} "
            f"and the constants {list(TRAJECTORY_CONSTANTS)}"
        )
    arrays = {key: np.asarray(value, dtype=float) for key, value in trajectory.items()}
    series = [key for key in arrays if key in TRAJECTORY_SERIES]
    if series and "t_s" not in arrays:
        raise ValueError(f"EpisodeResult.trajectory has series {series} but no t_s to time them")
    for key, value in arrays.items():
        if key in TRAJECTORY_CONSTANTS and value.ndim != 0:
            raise ValueError(f"EpisodeResult.trajectory[{key!r}] must be a scalar, got shape {value.shape}")
        if key in TRAJECTORY_SERIES and (value.ndim != 1 or len(value) != len(arrays["t_s"])):
            raise ValueError(
                f"EpisodeResult.trajectory[{key!r}] must be 1-D with len(t_s) = {len(arrays['t_s'])} samples, "
                f"got shape {value.shape}"
            )
    return arrays


def _measured(doc: str, **bounds: float) -> Any:
    """A field with no default, its bounds checked like :func:`~lipm_push_env.core.params.bounded`'s."""
    return dataclasses.field(metadata={**bounds, "doc": doc})


@dataclasses.dataclass(frozen=True)
class EpisodeResult(Params):
    """What one episode of one policy on one scenario gave; one row of the report's tables.

    The episode function fills every field without a default (:meth:`for_episode` copies the
    scenario's); the runner sets ``scenario_id`` and ``wall_time_s``. ``wall_time_s`` and
    ``trajectory`` take no part in equality: two runs of one episode are equal when everything
    the physics decided is.
    """

    policy: str
    seed: int = _measured("seed of env.reset", ge=0)
    obstacle_kind: str
    obstacle_mass_kg: float
    friction: float
    damping_n_s_m: float
    contact_phase: float
    stiffness_n_m: float
    outcome: str
    """One of :data:`~lipm_push_env.envs.outcomes.OUTCOMES` (``info["outcome"]`` at the episode's end)."""
    is_success: bool
    """``info["is_success"]`` at the episode's end: what the success rate counts."""
    episode_return: float = _measured("sum of the rewards")
    episode_steps: int = _measured("environment steps taken", ge=0)
    sim_time_s: float = _measured("simulated time at the end [s]", ge=0)
    final_gap_m: float = _measured("distance from the robot's front surface to the obstacle at the end, negative inside [m]")
    max_push_force_n: float = _measured("largest true arm push force during the episode [N]", ge=0)
    min_zmp_margin_m: float = _measured("smallest distance of the ZMP inside the support interval, negative outside [m]")
    demand: str = ""
    """What the obstacle demanded (``info["demand"]``: one of :data:`~lipm_push_env.envs.outcomes.REQUIREMENTS`; "" where not recorded)."""
    scenario_id: int = bounded(UNASSIGNED_ID, ge=UNASSIGNED_ID, doc="index of the scenario in its set (set by the runner)")
    wall_time_s: float = dataclasses.field(default=0.0, compare=False, metadata={"ge": 0, "doc": "wall-clock time of the episode, set by the runner [s]"})
    trajectory: dict[str, np.ndarray] | None = dataclasses.field(default=None, compare=False, repr=False)
    """Time series for the example figures (keys: :data:`TRAJECTORY_SERIES`, :data:`TRAJECTORY_CONSTANTS`)."""

    def __post_init__(self) -> None:
        if not isinstance(self.policy, str) or not POLICY_NAME.fullmatch(self.policy):
            raise ValueError(f"EpisodeResult.policy must be a name of letters, digits, '_', '.', '-', got {self.policy!r}")
        if self.outcome not in OUTCOMES:
            raise ValueError(f"EpisodeResult.outcome must be one of {OUTCOMES}, got {self.outcome!r}")
        if not isinstance(self.is_success, (bool, np.bool_)):
            raise ValueError(f"EpisodeResult.is_success must be a bool, got {self.is_success!r}")
        if self.demand not in ("", *REQUIREMENTS):
            raise ValueError(f"EpisodeResult.demand must be one of {REQUIREMENTS} or '', got {self.demand!r}")
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            # numpy scalars from the episode function become plain numbers, so results compare and serialise alike
            if f.type == "int" and isinstance(value, numbers.Integral) and not isinstance(value, bool):
                object.__setattr__(self, f.name, int(value))
            elif f.type == "float" and isinstance(value, numbers.Real) and not isinstance(value, bool):
                object.__setattr__(self, f.name, float(value))
        object.__setattr__(self, "is_success", bool(self.is_success))
        object.__setattr__(self, "trajectory", _validated_trajectory(self.trajectory))
        super().__post_init__()
        self.scenario  # noqa: B018 -- building it checks the scenario's fields by Scenario's rules

    @classmethod
    def for_episode(cls, policy: str, scenario: Scenario, seed: int, **measured: Any) -> EpisodeResult:
        """A result for ``policy`` on ``scenario`` reset with ``seed``; ``measured`` holds the other fields."""
        if not isinstance(scenario, Scenario):
            raise ValueError(f"scenario must be a Scenario, got {type(scenario).__name__}")
        return cls(policy=policy, seed=seed, **scenario.as_options(), **measured)

    @property
    def is_safe(self) -> bool:
        """No collision and no fall (``info["is_safe"]`` at the episode's end)."""
        return is_safe(self.outcome)

    @property
    def scenario(self) -> Scenario:
        """The scenario the episode ran on."""
        return Scenario(**{key: getattr(self, key) for key in SCENARIO_KEYS})

    def to_record(self) -> dict[str, Any]:
        """The scalar fields as a JSON-ready dict (the trajectory is stored apart)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "trajectory"}

    @classmethod
    def from_record(cls, record: Mapping[str, Any], trajectory: Mapping[str, Any] | None = None) -> EpisodeResult:
        """The inverse of :meth:`to_record`."""
        return cls(**record, trajectory=trajectory)


RECORD_FIELDS = tuple(f.name for f in dataclasses.fields(EpisodeResult) if f.name != "trajectory")
"""The columns of the per-episode tables, in order."""
