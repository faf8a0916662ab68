"""The MuJoCo biped: its names, loading with parameters applied, index arrays, and the obstacle.

``assets/biped.xml`` holds the robot's geometry and masses (the paper's Table 1); this module
applies what the parameter dataclasses set (servo gains and limits, arm motor limits, timestep,
integrator) and reads from the compiled model, by the names of :mod:`lipm_push_env.robot.names`, what
the controller needs: addresses, link lengths, the soles.
Nothing is looked up by name after :class:`Biped` is built, so the control loop stays cheap.

The obstacle (the body named ``obstacle``) slides along x on its own joint: a
frictionloss of ``mu m g`` on that joint gives Coulomb friction, its damping the viscous
resistance, and an equality constraint locks it in place for a wall. :func:`configure_obstacle`
sets kind, mass, friction, damping and position before a run, without editing XML.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from importlib.resources import files
from typing import NamedTuple

import mujoco
import numpy as np

from lipm_push_env.core.params import ArmParams, ObstacleParams, ServoParams, SimParams

from .names import (
    ARM_ACTUATORS,
    COM_VELOCITY_SENSOR,
    FRONT_SURFACE_SITE,
    LEG_ACTUATORS,
    OBSTACLE_ANCHOR_BODY,
    OBSTACLE_BODY,
    OBSTACLE_GEOM,
    OBSTACLE_JOINT,
    OBSTACLE_LOCK,
    LOOK_PREFIX,
    ROOT_BODY,
    ROOT_JOINTS,
    SIDES,
    UPPER_BODY,
    body,
    foot_contact_sensor,
    hand_geom,
    look_geom_prefix,
    sole_geom,
)

NO_OBSTACLE_X_M = 1000.0
"""Where ``kind="none"`` parks the (locked) obstacle: far beyond any walk."""
WALL_MASS_KG = 1000.0
"""Mass a wall gets, so that MuJoCo's soft lock is stiff (it scales with the locked mass)."""

_ASSET = "biped.xml"


def asset_path() -> str:
    """Path of the biped's MJCF file inside the installed package."""
    return str(files("lipm_push_env.assets") / _ASSET)


def biped_spec() -> mujoco.MjSpec:
    """A fresh spec of the biped's MJCF file (to add bodies to before compiling)."""
    return mujoco.MjSpec.from_file(asset_path())


def build_model(
    servo: ServoParams = ServoParams(),
    arm: ArmParams = ArmParams(),
    sim: SimParams = SimParams(),
    add_to_spec: Callable[[mujoco.MjSpec], None] | None = None,
) -> mujoco.MjModel:
    """Compile the biped and apply servo gains and limits, arm motor limits, timestep, integrator.

    ``add_to_spec`` adds bodies to the biped's spec before it is compiled (the obstacle units of
    :class:`~lipm_push_env.sim.obstacles.stage.Stage`); without it the file is compiled as it is.
    """
    if add_to_spec is None:
        model = mujoco.MjModel.from_xml_path(asset_path())
    else:
        spec = biped_spec()
        bare = spec.compile()
        add_to_spec(spec)
        model = spec.compile()
        # What the renderer's free camera and scale follow: the biped's, not a world stretched
        # to parked obstacles far away (the physics' statistics stay as compiled).
        model.stat.extent, model.stat.center = bare.stat.extent, bare.stat.center
    model.opt.timestep = sim.timestep_s
    model.opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{sim.integrator.upper()}")
    leg_limits = {"hip": servo.hip_torque_max_nm, "knee": servo.knee_torque_max_nm, "ankle": servo.ankle_torque_max_nm}
    for name in LEG_ACTUATORS:
        i = model.actuator(name).id
        # Set-point servo on the activation: force = kp (act - q) - kv qdot (see assets/biped.xml).
        model.actuator_gainprm[i, 0] = servo.kp_nm_per_rad
        model.actuator_biasprm[i, :3] = (0.0, -servo.kp_nm_per_rad, -servo.kv_nm_s_per_rad)
        _limit_force(model, i, leg_limits[name.split("_", 1)[1]])
    arm_limits = {"shoulder": arm.shoulder_torque_max_nm, "elbow": arm.elbow_torque_max_nm}
    for name in ARM_ACTUATORS:
        _limit_force(model, model.actuator(name).id, arm_limits[name.split("_", 1)[1]])
    return model


def _limit_force(model: mujoco.MjModel, actuator: int, limit_nm: float) -> None:
    model.actuator_forcelimited[actuator] = 1
    model.actuator_forcerange[actuator] = (-limit_nm, limit_nm)


def index_slice(indices) -> slice | np.ndarray:
    """``slice(first, last + 1)`` for consecutive ascending indices, else the indices unchanged."""
    first, last = int(indices[0]), int(indices[-1])
    return slice(first, last + 1) if list(indices) == list(range(first, last + 1)) else indices


class IndexSlices(NamedTuple):
    """:class:`Biped`'s index arrays of the same names as slices where possible (:attr:`Biped.slices`)."""

    root_qpos: slice | np.ndarray
    leg_qpos: slice | np.ndarray
    arm_qpos: slice | np.ndarray
    arm_dof: slice | np.ndarray
    leg_act: slice | np.ndarray
    leg_actuators: slice | np.ndarray
    arm_actuators: slice | np.ndarray


@dataclasses.dataclass(frozen=True)
class Biped:
    """Addresses and geometry of the biped, read once from a compiled model.

    Index arrays follow :data:`~lipm_push_env.robot.names.SIDES` x :data:`~lipm_push_env.robot.names.LEG_JOINTS` (left hip, knee, ankle, right hip,
    knee, ankle) and :data:`~lipm_push_env.robot.names.SIDES` x :data:`~lipm_push_env.robot.names.ARM_JOINTS`. Lengths in metres, in the sagittal plane;
    "pelvis frame" is the root body's frame (origin on the hip axis, upright at zero pitch).
    """

    root_qpos: np.ndarray
    """qpos addresses of root_x, root_z, root_pitch."""
    root_dof: np.ndarray
    leg_qpos: np.ndarray
    leg_dof: np.ndarray
    leg_actuators: np.ndarray
    leg_act: np.ndarray
    """Activation addresses of the leg servos (their set-points)."""
    arm_qpos: np.ndarray
    arm_dof: np.ndarray
    arm_actuators: np.ndarray
    root_body: int
    sole_geoms: dict[str, int]
    hand_geoms: dict[str, int]
    hand_sites: dict[str, int]
    foot_contact_adr: dict[str, int]
    """sensordata address of each foot's contact sensor: found, net force (world, on the sole), centre of pressure."""
    com_velocity_adr: int
    """sensordata address of the whole robot's COM velocity (world x, y, z)."""
    front_surface_site: int
    """Site on the front surface (its world x is the surface's while the body is upright)."""
    robot_geoms: np.ndarray
    """Every geom of the robot (links, feet, soles, hands)."""
    obstacle_body: int
    obstacle_geom: int
    obstacle_qpos: int
    obstacle_dof: int
    obstacle_lock: int
    pelvis_offset_m: tuple[float, float]
    """World (x, z) of the hip axis at root_x = root_z = 0."""
    hip_offset_m: tuple[float, float]
    """Hip axis (x, z) in the pelvis frame (the same for both legs in the sagittal plane)."""
    thigh_m: float
    shin_m: float
    ankle_height_m: float
    """Height of the ankle axis above the floor when the sole is flat on it."""
    sole_length_m: float
    shoulder_m: tuple[float, float]
    """Shoulder axis (x, z) in the pelvis frame."""
    upper_arm_m: float
    lower_arm_m: float
    """l1 and l2 of eq. 5: shoulder to elbow, elbow to the arm tip (the hand's centre)."""
    hand_radius_m: float
    front_surface_x_m: float
    """x of the robot's front surface (the lower and upper body's front faces) in the pelvis frame."""
    robot_mass_kg: float

    @classmethod
    def from_model(cls, model: mujoco.MjModel) -> Biped:
        def ids(kind, names):
            return np.array([getattr(model, kind)(n).id for n in names], dtype=int)

        def joint_adr(names, field):
            return np.array([int(getattr(model.joint(n), field)[0]) for n in names], dtype=int)

        leg_names = LEG_ACTUATORS
        arm_names = ARM_ACTUATORS
        leg_act_ids = ids("actuator", leg_names)
        root = model.body(ROOT_BODY).id
        left = SIDES[0]
        thigh, shin, foot = (model.body(body(left, p)).id for p in ("thigh", "shin", "foot"))
        upper_arm, lower_arm, hand = (model.body(body(left, p)).id for p in ("upper_arm", "lower_arm", "hand"))
        sole = model.geom(sole_geom(left))
        upper = model.body(UPPER_BODY).id
        robot_bodies = [b for b in range(model.nbody) if model.body_rootid[b] == root]
        obstacle_joint = model.joint(OBSTACLE_JOINT)
        return cls(
            root_qpos=joint_adr(ROOT_JOINTS, "qposadr"),
            root_dof=joint_adr(ROOT_JOINTS, "dofadr"),
            leg_qpos=joint_adr(leg_names, "qposadr"),
            leg_dof=joint_adr(leg_names, "dofadr"),
            leg_actuators=leg_act_ids,
            leg_act=model.actuator_actadr[leg_act_ids].astype(int),
            arm_qpos=joint_adr(arm_names, "qposadr"),
            arm_dof=joint_adr(arm_names, "dofadr"),
            arm_actuators=ids("actuator", arm_names),
            root_body=root,
            sole_geoms={s: model.geom(sole_geom(s)).id for s in SIDES},
            hand_geoms={s: model.geom(hand_geom(s)).id for s in SIDES},
            hand_sites={s: model.site(hand_geom(s)).id for s in SIDES},
            foot_contact_adr={s: int(model.sensor(foot_contact_sensor(s)).adr[0]) for s in SIDES},
            com_velocity_adr=int(model.sensor(COM_VELOCITY_SENSOR).adr[0]),
            front_surface_site=model.site(FRONT_SURFACE_SITE).id,
            robot_geoms=np.flatnonzero(np.isin(model.geom_bodyid, robot_bodies)),
            obstacle_body=model.body(OBSTACLE_BODY).id,
            obstacle_geom=model.geom(OBSTACLE_GEOM).id,
            obstacle_qpos=int(obstacle_joint.qposadr[0]),
            obstacle_dof=int(obstacle_joint.dofadr[0]),
            obstacle_lock=model.equality(OBSTACLE_LOCK).id,
            pelvis_offset_m=(float(model.body_pos[root, 0]), float(model.body_pos[root, 2])),
            hip_offset_m=(float(model.body_pos[thigh, 0]), float(model.body_pos[thigh, 2])),
            thigh_m=float(-model.body_pos[shin, 2]),
            shin_m=float(-model.body_pos[foot, 2]),
            # The sole capsule's lowest point is the floor contact: axis height minus its radius.
            ankle_height_m=float(-(model.geom_pos[sole.id, 2] - model.geom_size[sole.id, 0])),
            # Contacts sit under the capsule's two end centres, so they span twice its half-length.
            sole_length_m=float(2.0 * model.geom_size[sole.id, 1]),
            shoulder_m=(
                float(model.body_pos[upper, 0] + model.body_pos[upper_arm, 0]),
                float(model.body_pos[upper, 2] + model.body_pos[upper_arm, 2]),
            ),
            upper_arm_m=float(model.body_pos[lower_arm, 0]),
            lower_arm_m=float(model.body_pos[hand, 0]),
            hand_radius_m=float(model.geom_size[model.geom(hand_geom(left)).id, 0]),
            front_surface_x_m=float(model.site_pos[model.site(FRONT_SURFACE_SITE).id, 0]),
            robot_mass_kg=float(model.body_subtreemass[root]),
        )

    @functools.cached_property
    def slices(self) -> IndexSlices:
        """The index arrays the control loop reads and writes every update, as slices where their
        indices are consecutive (numpy reads and assigns through a slice several times faster)."""
        return IndexSlices(*(index_slice(getattr(self, name)) for name in IndexSlices._fields))

    def pelvis_pose(self, data: mujoco.MjData) -> tuple[float, float, float]:
        """World (x, z) of the hip axis and the upper body's pitch (positive leaning back)."""
        x, z, pitch = data.qpos[self.root_qpos]
        return float(x) + self.pelvis_offset_m[0], float(z) + self.pelvis_offset_m[1], float(pitch)

    def com(self, data: mujoco.MjData) -> tuple[float, float]:
        """World (x, z) of the whole robot's centre of mass (obstacle excluded), as of the last forward pass."""
        c = data.subtree_com
        return c.item(self.root_body, 0), c.item(self.root_body, 2)


def configure_obstacle(model: mujoco.MjModel, data: mujoco.MjData, obstacle: ObstacleParams) -> None:
    """Set the obstacle's kind, mass, friction, damping, spring and position for the next run.

    Changes the model (mass, inertia, joint friction, damping and stiffness, the lock's initial state, the
    body's and its anchor's position, which look of :func:`show_obstacle_kind` shows) and resets the obstacle's joint in ``data`` to rest at ``obstacle.x_m``.
    Call before stepping; it runs ``mj_setConst`` and ``mj_forward``, so it belongs to a reset,
    not to the control loop.
    """
    b = model.body(OBSTACLE_BODY).id
    joint = model.joint(OBSTACLE_JOINT)
    lock = model.equality(OBSTACLE_LOCK).id
    movable = obstacle.kind in ("sliding", "viscous", "board")
    mass = obstacle.mass_kg if movable else WALL_MASS_KG
    model.body_inertia[b] *= mass / model.body_mass[b]
    model.body_mass[b] = mass
    gravity = float(-model.opt.gravity[2])
    model.dof_frictionloss[joint.dofadr[0]] = obstacle.friction * mass * gravity if movable else 0.0
    model.dof_damping[joint.dofadr[0]] = obstacle.damping_n_s_per_m if movable else 0.0
    # A board's spring pulls the joint back to 0, its rest place (qpos_spring, springref = 0).
    model.jnt_stiffness[joint.id] = obstacle.stiffness_n_per_m
    half_thickness = float(model.geom_size[model.geom(OBSTACLE_GEOM).id, 0])
    x = NO_OBSTACLE_X_M if obstacle.kind == "none" else obstacle.x_m
    for placed in (b, model.body(OBSTACLE_ANCHOR_BODY).id):  # the anchor's looks start where the obstacle does
        model.body_pos[placed, 0] = x + half_thickness
    model.eq_active0[lock] = not movable
    data.eq_active[lock] = not movable
    data.qpos[joint.qposadr[0]] = 0.0
    data.qvel[joint.dofadr[0]] = 0.0
    show_obstacle_kind(model, obstacle.kind)
    # Constraint softness scales with the inverse inertia computed at compile time: refresh it on
    # scratch data, since mj_setConst overwrites the state of the data it is given.
    mujoco.mj_setConst(model, mujoco.MjData(model))
    mujoco.mj_forward(model, data)


def show_obstacle_kind(model: mujoco.MjModel, kind: str) -> None:
    """Make the obstacle look like ``kind``: its ``look_<kind>`` geoms opaque, the other kinds' and
    the contact plate (named ``obstacle``) transparent; ``kind="none"`` hides them all.

    Only colours change: the look geoms neither touch anything nor weigh anything (class ``look``
    of ``assets/biped.xml``), so what is shown never changes the motion.
    """
    prefix = look_geom_prefix(kind)
    for geom in range(model.ngeom):
        name = model.geom(geom).name
        if name.startswith(LOOK_PREFIX) or name == OBSTACLE_GEOM:
            model.geom_rgba[geom, 3] = float(name.startswith(prefix))


def obstacle_face_x(biped: Biped, model: mujoco.MjModel, data: mujoco.MjData) -> float:
    """World x of the obstacle's rear face now (it moves for the movable kinds)."""
    return float(data.geom_xpos[biped.obstacle_geom, 0] - model.geom_size[biped.obstacle_geom, 0])

