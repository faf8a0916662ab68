"""Every obstacle kind of :data:`~lipm_push_env.sim.obstacles.KINDS` hosted in one compiled model:
the one an episode meets in front of the robot, the others parked out of reach.

An environment that can draw any of the kinds keeps one ``MjModel`` for good (its controller, its
observers and a viewer hold its arrays), so a kind cannot be compiled in for an episode and out
for the next. :class:`Stage` adds one unit of each kind to the host's spec before it is compiled
(:meth:`Stage.add_to`), each parked at its own place far beyond any walk. :meth:`Stage.configure`
then places the episode's unit, with its drawn parameters, where the robot will touch it: it
compiles the host's spec again with that unit in place (about 3 ms for the biped) and copies the
rows of every unit's bodies, joints, degrees of freedom, geoms and equalities from that compile
into the live model. The host's own rows (the robot's, which the perturbations change) are left
as they are, and the unit's rows are exactly what a model compiled with it would hold: mass and
inertia from its geoms, the inverse weights MuJoCo's constraint softness scales with, collision
bounds. Parked units neither touch the robot nor each other (obstacle geoms collide with the
robot's only), and their joints rest.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Mapping
from typing import Any

import mujoco
import numpy as np

from lipm_push_env.core.params import Params

from . import KINDS
from .unit import ObstacleUnit

PARK_X_M = 2000.0
"""Where the first parked unit's face is; the others follow :data:`PARK_SPACING_M` apart [m]."""
PARK_SPACING_M = 100.0
"""Distance between parked units' faces [m]."""
ROW_PREFIXES = {"body": "nbody", "jnt": "njnt", "dof": "nv", "geom": "ngeom", "eq": "neq"}
"""The model's per-element arrays a unit has rows in: their name prefix -> the model's count of them."""
QPOS_ARRAYS = ("qpos0", "qpos_spring")
"""The model's per-qpos arrays a unit has entries in."""


def _rows(model: mujoco.MjModel, prefix: str, names: Callable[[int], str], starts: str) -> np.ndarray:
    count = getattr(model, ROW_PREFIXES[prefix])
    return np.array([i for i in range(count) if names(i).startswith(starts)], dtype=int)


class Stage:
    """One unit of every kind in one model; :meth:`configure` puts the episode's in front of the robot.

    Args:
        host_spec: makes a fresh spec of the host (the biped without obstacle units), the same at
            every call.
        kinds: the kinds hosted, names of :data:`~lipm_push_env.sim.obstacles.KINDS`.
    """

    def __init__(self, host_spec: Callable[[], mujoco.MjSpec], kinds: tuple[str, ...] = tuple(KINDS)):
        unknown = [kind for kind in kinds if kind not in KINDS]
        if unknown:
            raise ValueError(f"Stage kinds {unknown} are not obstacle kinds {tuple(KINDS)}")
        self._host_spec = host_spec
        self.kinds = tuple(kinds)
        self.units: dict[str, ObstacleUnit] = {kind: KINDS[kind](KINDS[kind].params_type()) for kind in self.kinds}
        """Each hosted kind's unit, with the parameters it was last configured with."""
        self.active: ObstacleUnit | None = None
        """The unit in front of the robot in this episode (None: every unit parked)."""
        self._model: mujoco.MjModel | None = None
        self._data: mujoco.MjData | None = None

    @staticmethod
    def park_x_m(index: int) -> float:
        """Face x of the ``index``-th hosted kind's parking place [m]."""
        return PARK_X_M + PARK_SPACING_M * index

    def add_to(self, spec: mujoco.MjSpec, placed: Mapping[str, tuple[Params, float]] | None = None) -> None:
        """Add every hosted unit to ``spec``: those in ``placed`` (kind -> (params, face x)) there,
        the others parked with their current parameters."""
        placed = placed or {}
        for index, kind in enumerate(self.kinds):
            params, face_x = placed.get(kind, (self.units[kind].params, self.park_x_m(index)))
            KINDS[kind](params).add_to(spec, face_x)

    def compile(self, placed: Mapping[str, tuple[Params, float]] | None = None) -> mujoco.MjModel:
        """The host's model with every unit added (:meth:`add_to`)."""
        spec = self._host_spec()
        self.add_to(spec, placed)
        return spec.compile()

    def bind(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Take the live model (compiled from a spec through :meth:`add_to`) and its data, and find
        every unit's rows in it."""
        self._model, self._data = model, data
        namers = {
            "body": lambda i: model.body(i).name, "jnt": lambda i: model.joint(i).name,
            "geom": lambda i: model.geom(i).name, "eq": lambda i: model.equality(i).name,
        }
        starts = tuple(f"{unit.prefix}_" for unit in self.units.values())
        self._rows = {prefix: np.concatenate([_rows(model, prefix, namer, s) for s in starts]) for prefix, namer in namers.items()}
        joints = self._rows["jnt"]
        self._rows["dof"] = model.jnt_dofadr[joints]
        self._qpos = model.jnt_qposadr[joints]
        self._mocap = [(int(model.body_mocapid[b]), int(b)) for b in self._rows["body"] if model.body_mocapid[b] >= 0]
        """(mocap id, body id) of every unit's mocap body."""
        self.geoms = frozenset(
            int(model.geom(unit.name(part)).id) for unit in self.units.values() for part in unit.touch_geoms
        )
        """Ids of every unit's geoms the robot can touch."""
        self._arrays = {
            name: getattr(model, name) for name in dir(model)
            if name.split("_", 1)[0] in ROW_PREFIXES and "_" in name and isinstance(getattr(model, name), np.ndarray)
        }

    def configure(self, kind: str | None, params: Params | None = None, face_x_m: float = 0.0) -> ObstacleUnit | None:
        """Put the unit of ``kind`` with ``params`` in front of the robot, its face at ``face_x_m``,
        and park every other (``kind=None``: park them all); returns the active unit.

        The units' joints rest in ``data`` and the active unit's script starts afresh (:meth:`~lipm_push_env.sim.obstacles.unit.ObstacleUnit.bind`).
        Call at a reset, after the host's data is restored; run ``mj_forward`` before stepping.
        """
        if self._model is None:
            raise RuntimeError("Stage.configure before Stage.bind")
        model, data = self._model, self._data
        placed = {}
        if kind is not None:
            if kind not in self.units:
                raise ValueError(f"obstacle kind {kind!r} is not hosted here; the hosted kinds are {self.kinds}")
            if not isinstance(params, KINDS[kind].params_type):
                raise ValueError(f"a {kind} takes {KINDS[kind].params_type.__name__}, got {type(params).__name__}")
            placed[kind] = (params, face_x_m)
        fresh = self.compile(placed)
        for name, live in self._arrays.items():
            rows = self._rows[name.split("_", 1)[0]]
            live[rows] = getattr(fresh, name)[rows]
        for name in QPOS_ARRAYS:
            getattr(model, name)[self._qpos] = getattr(fresh, name)[self._qpos]
        data.qpos[self._qpos] = model.qpos0[self._qpos]
        data.qvel[self._rows["dof"]] = 0.0
        for mocap, body in self._mocap:
            data.mocap_pos[mocap] = model.body_pos[body]
            data.mocap_quat[mocap] = model.body_quat[body]
        for eq in self._rows["eq"]:
            data.eq_active[eq] = model.eq_active0[eq]
        self.active = None
        if kind is not None:
            unit = self.units[kind] = KINDS[kind](params)
            unit.bind(model, data)
            self.active = unit
        return self.active

    def face_x_m(self) -> float:
        """World x now of the active unit's face the robot walks into (as of the last forward pass)."""
        return self.active.face_x_m(self._model, self._data)

    def snapshot(self) -> dict[str, Any]:
        """The active unit and its script's state (the physics' state is the host's data)."""
        return {"active": self.active, "state": None if self.active is None else copy.copy(self.active.__dict__)}

    def restore(self, snapshot: dict[str, Any]) -> None:
        """Go back to a :meth:`snapshot` taken since the last :meth:`configure` (same unit placed)."""
        self.active = snapshot["active"]
        if self.active is not None:
            self.active.__dict__.update(snapshot["state"])


def has_script(unit: ObstacleUnit | None) -> bool:
    """Whether ``unit`` has a scripted part to run before every physics step."""
    return unit is not None and type(unit).before_step is not ObstacleUnit.before_step
