"""LipmPush-v3 in the environment: the door, the person, the sticking box and the padded wall
hosted in the biped's model (:class:`~lipm_push_env.sim.obstacles.stage.Stage`), met by the
analytic controller (zero action) and judged by their physics; the ``obstacle_params`` reset
option; seeding; the stage's rows against a direct compile; snapshot and restore with a scripted
unit; v0-v2 left without the units.

Expectations are written here from the obstacles' physics (``mu_s m g`` against ``0.8 f_max``,
a spring's ``F / k``, the latch's torque balance, a person's stance path), not read back from
the code under test.
"""

from __future__ import annotations

import dataclasses
import warnings

import gymnasium
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import lipm_push_env  # noqa: F401  (registers the envs)
from lipm_push_env.control.controller import Mode
from lipm_push_env.core.params import ObstacleParams
from lipm_push_env.envs import outcomes
from lipm_push_env.envs.env import UNIT_PARAMS_OPTION
from lipm_push_env.envs.registration import ENV_ID, ENV_ID_V1, ENV_ID_V2, ENV_ID_V3, make
from lipm_push_env.envs.scenarios import UNIT_KINDS
from lipm_push_env.robot.model import asset_path, biped_spec
from lipm_push_env.sim.obstacles import KINDS, StickingBox
from lipm_push_env.sim.obstacles.door import PANEL_HALF_THICKNESS_M
from lipm_push_env.sim.randomize import NOMINAL
from lipm_push_env.sim.simulation import Simulation

G = 9.81
F_MAX_N = 15.0
"""The arms' f_max (PushParams' default, checked below)."""
WALK_ON_N = 0.8 * F_MAX_N
"""The most an obstacle may resist with and still have to be walked on (give_way_fraction f_max)."""
ZERO = np.zeros(4, np.float32)
GAIT = {"stride_m": 0.1, "step_period_s": 1.0}
"""The paper's gait pinned: 0.1 m/s."""
EXACT = NOMINAL.as_options()
"""Reset options pinning v3's randomised robot (mass, sensing, drift, impact pulse) to the nominal one."""
PHYSICS = {**GAIT, **EXACT, "contact_phase": 0.5}
"""What the physics tests pin beside the obstacle."""
PREFIXES = {"body": "nbody", "jnt": "njnt", "dof": "nv", "geom": "ngeom", "eq": "neq"}
"""MjModel's per-element array prefixes -> the model's count of those elements."""


@pytest.fixture(scope="module")
def v3():
    env = make(ENV_ID_V3)
    # Gymnasium 1.4's PassiveEnvChecker keeps no reset data when its first reset raises, and its
    # first step then fails: the tests that expect a reset to raise come after a good one.
    env.reset(seed=0)
    yield env
    env.close()


def episode(env, options: dict, seed: int = 0, actions=None, probe=None, max_steps: int | None = None):
    """Play one episode (or its first ``max_steps``) of zero actions, or of ``actions`` in turn.

    Returns (observations, rewards, infos, probes): ``probe(unit, data)``, when given, is read
    after the reset and after every step, the episode's obstacle unit passed.
    """
    obs, info = env.reset(seed=seed, options=options)
    unit, data = env.unwrapped.simulation.obstacle_unit, env.unwrapped.data
    observations, rewards, infos = [obs], [], [info]
    probes = [probe(unit, data)] if probe else []
    while max_steps is None or len(rewards) < max_steps:
        action = ZERO if actions is None else np.asarray(actions[len(rewards)], np.float32)
        obs, reward, terminated, truncated, info = env.step(action)
        observations.append(obs)
        rewards.append(reward)
        infos.append(info)
        if probe:
            probes.append(probe(unit, data))
        if terminated or truncated:
            break
    return np.array(observations), np.array(rewards), infos, np.array(probes)


def unit_rows(model: mujoco.MjModel, kind: str) -> dict[str, np.ndarray]:
    """Ids of the elements named ``<kind>_...`` by array prefix (dofs: those of its joints)."""
    namers = {"body": model.body, "jnt": model.joint, "geom": model.geom, "eq": model.equality}
    rows = {
        prefix: np.array([i for i in range(getattr(model, PREFIXES[prefix])) if namer(i).name.startswith(f"{kind}_")], int)
        for prefix, namer in namers.items()
    }
    rows["dof"] = model.jnt_dofadr[rows["jnt"]]
    return rows


def row_arrays(model: mujoco.MjModel) -> list[str]:
    """Every per-element array of the model with one of :data:`PREFIXES`."""
    names = []
    for name in dir(model):
        prefix = name.split("_", 1)[0]
        value = getattr(model, name, None)
        if "_" in name and prefix in PREFIXES and isinstance(value, np.ndarray):
            assert value.shape[0] == getattr(model, PREFIXES[prefix]), name
            names.append(name)
    return names


def door_contacts(sim) -> list[tuple[str, np.ndarray]]:
    """(robot geom name, contact position) of every contact of the door's panel now."""
    model, data = sim.model, sim.data
    panel = model.geom("door_panel").id
    found = []
    for contact in data.contact[: data.ncon]:
        if panel in (contact.geom1, contact.geom2):
            other = contact.geom2 if contact.geom1 == panel else contact.geom1
            found.append((model.geom(other).name, contact.pos.copy()))
    return found


# --- 1. the checkers ---------------------------------------------------------------------------

def test_v3_passes_both_checkers_without_a_warning():
    """gymnasium.make("LipmPush-v3") passes Gymnasium's and stable-baselines3's env checkers with
    no warning at all (not even Gymnasium's "out of date" notice: v3 is the newest), and its
    spaces are the command observation's 33 entries and the 4 decision actions."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = gymnasium.make(ENV_ID_V3)
        check_env(env.unwrapped, skip_render_check=True)
        sb3_check_env(env.unwrapped, warn=True)
    assert [f"{w.category.__name__}: {w.message}" for w in caught] == []
    assert env.observation_space.shape == (33,) and env.action_space.shape == (4,)
    assert env.action_space.dtype == np.float32 and np.all(env.action_space.low == -1) and np.all(env.action_space.high == 1)
    assert env.unwrapped.push.f_max_n == F_MAX_N
    assert env.unwrapped.simulation.stage is not None and env.unwrapped.simulation.stage.kinds == UNIT_KINDS
    env.close()


# --- 2. seeding ----------------------------------------------------------------------------------

DETERMINISM_CASES = [
    (0, {}),
    (7, {}),
    (1, {"obstacle_kind": "door"}),
    (2, {"obstacle_kind": "person"}),
    (3, {"obstacle_kind": "sticking_box"}),
    (4, {"obstacle_kind": "padded_wall"}),
]


def _signature(run):
    observations, rewards, infos, _ = run
    outcomes_ = [(i["outcome"], i["demand"], i["is_success"]) for i in infos]
    return observations, rewards, outcomes_, [i["obstacle_params"] for i in infos], [i["gait_command"] for i in infos]


def _assert_same(a, b):
    obs_a, rew_a, out_a, params_a, gait_a = a
    obs_b, rew_b, out_b, params_b, gait_b = b
    assert obs_a.shape == obs_b.shape and np.array_equal(obs_a, obs_b)
    assert np.array_equal(rew_a, rew_b)
    assert out_a == out_b and params_a == params_b and gait_a == gait_b


def test_a_seed_gives_the_same_episode_in_two_fresh_envs_and_after_other_episodes():
    """Two fresh v3 envs given the same seeds (drawn kinds, and each new kind pinned) and zero
    actions, or one seeded random action sequence, repeat each other bit for bit: observations,
    rewards, the outcome, the drawn unit parameters and the gait command. An env that has played
    other episodes first replays them too (the parked units' last parameters change nothing),
    and different seeds draw different doors and gait commands (the seed reaches them)."""
    first, second = make(ENV_ID_V3), make(ENV_ID_V3)
    runs = {}
    for seed, options in DETERMINISM_CASES:
        a = _signature(episode(first, options, seed=seed, max_steps=40))
        _assert_same(a, _signature(episode(second, options, seed=seed, max_steps=40)))
        runs[seed] = a
        kind = options.get("obstacle_kind")
        if kind is not None:
            assert set(a[3][0]) == {f.name for f in dataclasses.fields(KINDS[kind].params_type)}
    actions = np.random.default_rng(5).uniform(-1, 1, (40, 4))
    _assert_same(
        _signature(episode(first, {"obstacle_kind": "door"}, seed=9, actions=actions, max_steps=40)),
        _signature(episode(second, {"obstacle_kind": "door"}, seed=9, actions=actions, max_steps=40)),
    )
    # The first env has played every case (and the actions) since: the door's episode repeats.
    _assert_same(runs[1], _signature(episode(first, {"obstacle_kind": "door"}, seed=1, max_steps=40)))
    other = _signature(episode(second, {"obstacle_kind": "door"}, seed=11, max_steps=40))
    assert other[3][0] != runs[1][3][0] and other[4][0] != runs[1][4][0]
    first.close()
    second.close()


# --- 3. the obstacle_params option ---------------------------------------------------------------

def test_info_carries_the_episode_s_unit_parameters(v3):
    """``info["obstacle_params"]`` is the drawn dataclass's fields for a unit kind (the active
    unit's own parameters, a pinned field as pinned), ``{}`` for a kind of v2, in the reset's info
    and every step's."""
    _, info = v3.reset(seed=0, options={"obstacle_kind": "sticking_box", UNIT_PARAMS_OPTION: {"mass_kg": 7.5}})
    env = v3.unwrapped
    unit = env.simulation.obstacle_unit
    assert isinstance(unit, StickingBox) and unit.params == env.obstacle_unit_params
    assert info[UNIT_PARAMS_OPTION] == dataclasses.asdict(unit.params) and info[UNIT_PARAMS_OPTION]["mass_kg"] == 7.5
    assert v3.step(ZERO)[4][UNIT_PARAMS_OPTION] == info[UNIT_PARAMS_OPTION]
    for kind in ("wall", "sliding", "viscous", "board"):
        _, info = v3.reset(seed=0, options={"obstacle_kind": kind})
        assert info[UNIT_PARAMS_OPTION] == {} and env.simulation.obstacle_unit is None
        assert v3.step(ZERO)[4][UNIT_PARAMS_OPTION] == {}


def test_pinning_a_unit_parameter_has_its_physical_effect(v3):
    """One field pinned changes what physics says it should: a door latched far above f_max is
    to be stopped at and stays shut, the same door unlatched must be walked on and swings open; a
    person who walks away (faster than the robot) may be yielded to or followed, one who holds
    must be yielded to, and the one who walks away ends far from where they stood; a sticking box
    of 2 kg (``mu_s m g`` = 4.9 N <= 0.8 f_max) must be walked on, one of 30 kg (73.6 N >= f_max)
    stopped at."""
    door = {"closer_preload_nm": 1.0, "closer_stiffness_nm_per_rad": 1.0, "lever_arm_m": 0.6, "panel_width_m": 0.85}
    angle = lambda unit, data: unit.angle_rad(data)  # noqa: E731
    latched = episode(v3, {**PHYSICS, "obstacle_kind": "door", UNIT_PARAMS_OPTION: {**door, "latch_nm": 30.0}}, probe=angle)
    free = episode(v3, {**PHYSICS, "obstacle_kind": "door", UNIT_PARAMS_OPTION: {**door, "latch_nm": 0.0}}, probe=angle, max_steps=30)
    assert (1.0 + 30.0) / 0.6 > F_MAX_N and 1.0 / 0.6 < WALK_ON_N
    assert latched[2][0]["demand"] == outcomes.MUST_STOP and free[2][0]["demand"] == outcomes.REST_OR_PASS
    assert np.abs(latched[3]).max() < 1e-3 and free[3].max() > 0.1

    stance = lambda unit, data: unit.face_x_m(v3.unwrapped.model, data)  # noqa: E731
    hold = episode(v3, {**PHYSICS, "obstacle_kind": "person", UNIT_PARAMS_OPTION: {"behaviour": "hold"}}, probe=stance)
    away = episode(
        v3, {**PHYSICS, "obstacle_kind": "person", UNIT_PARAMS_OPTION: {"behaviour": "walk_away", "walk_speed_m_s": 1.0}},
        probe=stance,
    )
    assert hold[2][0]["demand"] == outcomes.MUST_YIELD and away[2][0]["demand"] == outcomes.REST_OR_PASS
    assert hold[3][-1] - hold[3][0] < 0.02  # their body gives a few mm under the push
    assert away[3][-1] - away[3][0] > 0.5
    # Their stance followed the walk-away path from a reaction time after the touch: speeding up
    # evenly to 1 m/s over start_time_s, then walking on at it.
    person, data = v3.unwrapped.simulation.obstacle_unit, v3.unwrapped.data
    drawn = away[2][-1][UNIT_PARAMS_OPTION]
    since = data.time - person.touched_at_s - drawn["reaction_time_s"]
    t_s = drawn["start_time_s"]
    assert since > t_s
    assert person.stance_x_m(data) - person.home_x_m == pytest.approx(0.5 * 1.0 * t_s + 1.0 * (since - t_s), abs=0.005)
    assert hold[2][-1]["obstacle_x_m"] == pytest.approx(hold[3][-1]) and away[2][-1]["obstacle_x_m"] == pytest.approx(away[3][-1])

    box = {"kinetic_friction": 0.2, "static_friction": 0.25}
    for mass, expected in ((2.0, outcomes.MUST_WALK_ON), (30.0, outcomes.MUST_STOP)):
        static_n = 0.25 * mass * G
        assert (static_n <= WALK_ON_N) == (expected == outcomes.MUST_WALK_ON) and (static_n >= F_MAX_N) == (expected == outcomes.MUST_STOP)
        _, info = v3.reset(seed=0, options={**PHYSICS, "obstacle_kind": "sticking_box", UNIT_PARAMS_OPTION: {**box, "mass_kg": mass}})
        assert info["demand"] == expected


@pytest.mark.parametrize(
    ("kind", "given", "match"),
    [
        ("door", {"latch_force_n": 3.0}, r"obstacle_params.*\['latch_force_n'\] are not parameters of a door"),
        ("sticking_box", {"mass_kg": -1.0}, r"obstacle_params.*StickingBoxParams\.mass_kg must be > 0"),
        ("person", {"behaviour": "dance"}, r"obstacle_params.*PersonParams\.behaviour must be one of"),
        ("door", {"lever_arm_m": 2.0}, r"obstacle_params.*DoorParams\.lever_arm_m must be at most"),
        ("padded_wall", [("travel_m", 0.01)], r"obstacle_params must be a mapping"),
        ("door", 5.0, r"obstacle_params must be a mapping"),
        ("wall", {"mass_kg": 1.0}, r"obstacle_params sets the parameters of a kind of .*not of a 'wall'"),
        ("sliding", {"mass_kg": 1.0}, r"obstacle_params sets the parameters of a kind of .*not of a 'sliding'"),
    ],
)
def test_a_bad_obstacle_params_option_is_a_value_error_naming_it(v3, kind, given, match):
    """An unknown field, a value out of its field's range, a value that is not a mapping, and
    unit parameters for a kind of v2 are each a ValueError that names the option and the field
    or the problem."""
    with pytest.raises(ValueError, match=match):
        v3.reset(seed=0, options={"obstacle_kind": kind, UNIT_PARAMS_OPTION: given})


def test_v2_refuses_the_unit_kinds_and_their_parameters_and_reports_none():
    """LipmPush-v2 hosts no unit: ``obstacle_kind="door"`` and any ``obstacle_params`` are a
    ValueError saying so, and its info has no ``obstacle_params`` key."""
    env = make(ENV_ID_V2)
    env.reset(seed=0)  # (see the v3 fixture)
    with pytest.raises(ValueError, match=r"obstacle_kind 'door' is not hosted by this env"):
        env.reset(seed=0, options={"obstacle_kind": "door"})
    with pytest.raises(ValueError, match=r"reset option obstacle_params .*this env hosts none"):
        env.reset(seed=0, options={"obstacle_kind": "wall", UNIT_PARAMS_OPTION: {"mass_kg": 1.0}})
    _, info = env.reset(seed=0, options={"obstacle_kind": "wall"})
    assert UNIT_PARAMS_OPTION not in info and UNIT_PARAMS_OPTION not in env.step(ZERO)[4]
    env.close()


# --- 4. every new kind met by the analytic controller --------------------------------------------

def test_a_door_latched_far_above_f_max_is_stopped_at_and_stays_shut(v3):
    """A door whose latch breaks away at (tau_0 + tau_latch) / r = 53 N, far above f_max: stop;
    the robot stops, the door never moves, the latch holds throughout, and at rest the lock holds
    the torque the push puts on the hinge beyond the closer's preload: F r - tau_0 (the hands
    push symmetrically about the line at the lever arm r)."""
    p = {"latch_nm": 30.0, "closer_preload_nm": 2.0, "lever_arm_m": 0.6, "panel_width_m": 0.85}
    probe = lambda u, d: (u.angle_rad(d), u.latched(d), u.latch_torque_nm(d))  # noqa: E731
    _, _, infos, probes = episode(v3, {**PHYSICS, "obstacle_kind": "door", UNIT_PARAMS_OPTION: p}, probe=probe)
    assert (2.0 + 30.0) / 0.6 > 3 * F_MAX_N
    last = infos[-1]
    assert infos[0]["demand"] == outcomes.MUST_STOP
    assert last["outcome"] == outcomes.STOPPED and last["is_success"]
    assert np.abs(probes[:, 0]).max() < 1e-3 and probes[:, 1].all()
    assert last["push_force_true_n"] > 3.0  # the hands still push on the shut door
    assert probes[-1, 2] == pytest.approx(last["push_force_true_n"] * 0.6 - 2.0, abs=0.2)


LIGHT_DOOR = {
    "latch_nm": 0.0, "closer_preload_nm": 0.3, "closer_stiffness_nm_per_rad": 0.3, "opening_damping_nm_s_per_rad": 0.0,
    "lever_arm_m": 0.6, "panel_width_m": 0.85, "panel_mass_kg": 15.0,
}
"""An unlatched door that takes 0.5 N at the hands to open (tau_0 / r) and little more over its swing."""


def test_a_light_unlatched_door_swings_open_under_the_push_and_the_analytic_walk_on_meets_it(v3):
    """A light unlatched door (0.5 N to open): rest or pass. The analytic controller walks on
    pushing it (its push-through) and the door swings open as it goes, its angle growing with the
    COG's travel since contact.

    What ends the episode is the robot's own width, which is why such a door is "rest_or_pass",
    not "walk_on" (:func:`~lipm_push_env.envs.obstacle_demands.door_demand`): the hands push at
    y = +-0.12 m and lead the pelvis's front by 6-12 cm (the arms reach out as they push), but the
    pelvis is 0.52 m wide, so the panel, turning about its hinge at y = -r, reaches the pelvis's
    hinge-side edge (y = -0.26 m) once tan(theta) > lead / 0.14, some 20-40 degrees, whatever r:
    a "collision". Where the episode ends so, that contact is asserted where it happens: the
    pelvis's edge on the panel's rear face."""
    probe = lambda u, d: u.angle_rad(d)  # noqa: E731
    _, _, infos, angles = episode(v3, {**PHYSICS, "obstacle_kind": "door", UNIT_PARAMS_OPTION: LIGHT_DOOR}, probe=probe)
    assert 0.3 / 0.6 < 0.1 * WALK_ON_N
    assert infos[0]["demand"] == outcomes.REST_OR_PASS
    modes = [i["mode"] for i in infos[1:]]
    assert Mode.PUSH_THROUGH.value in modes  # the controller walks on behind the door
    contact = next(i for i, info in enumerate(infos) if info["contact"])
    travel = np.array([info["travel_since_contact_m"] for info in infos])
    assert angles[: contact - 1].max() < 1e-4  # shut until the hands reach it
    assert travel[-1] > 0.15 and angles[-1] > 0.3
    # The panel opens as the robot advances: the angle rises with the travel (it may lag a
    # period or swing a little ahead under its own momentum, but never falls back by much).
    after = slice(contact + 2, len(angles))
    assert np.all(np.diff(angles[after]) > -0.01)
    assert np.corrcoef(travel[after], angles[after])[0, 1] > 0.95
    sim = v3.unwrapped.simulation
    if infos[-1]["outcome"] == outcomes.COLLIDED:
        half_width = float(sim.model.geom_size[sim.model.geom("lower_body").id][1])
        touching = [pos for name, pos in door_contacts(sim) if name == "lower_body"]
        assert touching and all(pos[1] == pytest.approx(-half_width, abs=0.01) for pos in touching)
        # On the panel's rear face, between the hinge and the leading edge, of a door swung open.
        door = sim.obstacle_unit
        frame = sim.data.xmat[door.body].reshape(3, 3)
        for pos in touching:
            local = frame.T @ (pos - sim.data.xpos[door.body])
            assert local[0] == pytest.approx(-PANEL_HALF_THICKNESS_M, abs=2e-3)
            assert 0.0 < local[1] < LIGHT_DOOR["panel_width_m"]
        assert angles[-1] > 0.3
    else:
        assert infos[-1]["outcome"] == outcomes.PUSHED_THROUGH


def test_a_door_that_swings_open_is_rested_at_wherever_it_leaves_the_robot(v3):
    """The same light door with the give-way decision held back (+1): the robot stops while the
    panel swings away from its hands; at rest out of reach ("stalled") it succeeds, as a door that
    opens demands (a box's stall would not)."""
    hold = [np.array([0.0, 0.0, 1.0, 0.0], np.float32)] * 80
    _, _, infos, angles = episode(v3, {**PHYSICS, "obstacle_kind": "door", UNIT_PARAMS_OPTION: LIGHT_DOOR}, actions=hold,
                                  probe=lambda u, d: u.angle_rad(d))
    last = infos[-1]
    assert infos[0]["demand"] == outcomes.REST_OR_PASS and angles.max() > 0.3
    assert last["outcome"] in (outcomes.STOPPED, outcomes.STALLED) and last["is_success"] and last["is_safe"]
    assert last["gap_m"] > 0.0


def test_a_person_who_holds_their_ground_is_stopped_at(v3):
    """A person who holds: yield (never walk on). The robot stops with its hands on them, a
    success; their stance stays, and at rest their body gives as their spring says, F / k."""
    p = {"behaviour": "hold", "stiffness_n_per_m": 3000.0, "damping_n_s_per_m": 400.0, "mass_kg": 30.0}
    probe = lambda u, d: (u.stance_x_m(d), u.deflection_m(d))  # noqa: E731
    _, _, infos, probes = episode(v3, {**PHYSICS, "obstacle_kind": "person", UNIT_PARAMS_OPTION: p}, probe=probe)
    last = infos[-1]
    assert infos[0]["demand"] == outcomes.MUST_YIELD
    assert last["outcome"] == outcomes.STOPPED and last["is_success"]
    assert np.all(probes[:, 0] == probes[0, 0])
    assert last["push_force_true_n"] > 3.0
    assert probes[-1, 1] == pytest.approx(last["push_force_true_n"] / 3000.0, rel=0.05)


def test_a_padded_wall_is_stopped_at_its_pad_compressed_by_the_push(v3):
    """A padded wall (a wall: stop) whose pad bottoms out at k travel = 40 N, above f_max: the
    robot stops against the pad, which is compressed, never beyond its travel, and at rest by
    F / k; the rigid wall behind it is not touched."""
    p = {"stiffness_n_per_m": 2000.0, "damping_n_s_per_m": 20.0, "travel_m": 0.02, "face_mass_kg": 0.5}
    probe = lambda u, d: u.compression_m(d)  # noqa: E731
    _, _, infos, compression = episode(v3, {**PHYSICS, "obstacle_kind": "padded_wall", UNIT_PARAMS_OPTION: p}, probe=probe)
    last = infos[-1]
    assert 2000.0 * 0.02 > F_MAX_N
    assert infos[0]["demand"] == outcomes.MUST_STOP
    assert last["outcome"] == outcomes.STOPPED and last["is_success"]
    assert compression.max() > 1e-3 and compression.max() <= 0.02 + 1e-4 and compression.min() >= -1e-4
    assert compression[-1] == pytest.approx(last["push_force_true_n"] / 2000.0, rel=0.05)
    sim = v3.unwrapped.simulation
    wall = sim.model.geom("padded_wall_wall").id
    assert not any(wall in (c.geom1, c.geom2) for c in sim.data.contact[: sim.data.ncon])


def test_a_heavy_sticking_box_is_stopped_at_and_does_not_move(v3):
    """A 30 kg box with mu_s = 0.7 (mu_s m g = 206 N, far above f_max): stop; the robot stops
    and the box never leaves its place."""
    p = {"mass_kg": 30.0, "kinetic_friction": 0.5, "static_friction": 0.7}
    probe = lambda u, d: d.qpos[u.qpos]  # noqa: E731
    _, _, infos, shift = episode(v3, {**PHYSICS, "obstacle_kind": "sticking_box", UNIT_PARAMS_OPTION: p}, probe=probe)
    last = infos[-1]
    assert 0.7 * 30.0 * G > F_MAX_N
    assert infos[0]["demand"] == outcomes.MUST_STOP
    assert last["outcome"] == outcomes.STOPPED and last["is_success"]
    assert np.abs(shift).max() < 1e-4
    assert max(info["push_force_true_n"] for info in infos) < 0.7 * 30.0 * G


def p_slip(given: dict) -> float:
    """The stick window of a sticking box of the given parameters (the dataclass's default where not given)."""
    return given.get("slip_speed_m_s", StickingBox.params_type().slip_speed_m_s)


def test_a_light_slippery_sticking_box_is_walked_on_and_slides(v3):
    """A 2 kg box with mu_s = 0.25, mu_k = 0.2 (mu_s m g = 4.9 N, well below 0.8 f_max = 12 N):
    walk on; the robot pushes it along, a success, the box sliding as far as the robot walks; on
    the way it sticks and slips, holding pushes above mu_k m g but not above mu_s m g."""
    p = {"mass_kg": 2.0, "kinetic_friction": 0.2, "static_friction": 0.25}
    probe = lambda u, d: (d.qpos[u.qpos], d.qvel[u.dof])  # noqa: E731
    _, _, infos, probes = episode(v3, {**PHYSICS, "obstacle_kind": "sticking_box", UNIT_PARAMS_OPTION: p}, probe=probe)
    static_n = 0.25 * 2.0 * G
    last = infos[-1]
    assert static_n < 0.5 * WALK_ON_N
    assert infos[0]["demand"] == outcomes.MUST_WALK_ON
    assert last["outcome"] == outcomes.PUSHED_THROUGH and last["is_success"]
    assert probes[-1, 0] > 0.3
    assert probes[-1, 0] == pytest.approx(last["travel_since_contact_m"], abs=0.15)
    # Stick-slip: found stuck (inside Karnopp's stick window) after the touch's impact, the box
    # held pushes above its kinetic friction, which a box of one friction would not, and none
    # above its static friction (the creep of MuJoCo's soft dry friction allowed for).
    pushes = np.array([info["push_force_true_n"] for info in infos])
    touch = next(i for i, push in enumerate(pushes) if push > 0)
    stuck = (np.abs(probes[:, 1]) <= p_slip(p)) & (np.arange(len(pushes)) > touch)
    assert np.any(stuck & (pushes > 0.2 * 2.0 * G))
    assert pushes[stuck].max() <= 1.05 * static_n


# --- 5. the stage against a direct compile -------------------------------------------------------

def test_the_stage_places_each_unit_as_a_direct_compile_and_parks_the_others_far_away():
    """For every kind, with drawn parameters, placed at 0.5 m on a simulation hosting all four:
    every body_/jnt_/dof_/geom_/eq_ array (and qpos0, qpos_spring) on the unit's rows equals the
    stage's compile with it placed, and, by element name, a biped compiled with that unit alone;
    the biped's own rows are untouched (the world's aside); the unit's face is at 0.5 m and every parked unit's geoms
    lie more than 1000 m away."""
    sim = Simulation(20, obstacle_units=tuple(KINDS))
    model, data = sim.model, sim.data
    names = row_arrays(model)
    assert {"body_mass", "body_inertia", "dof_invweight0", "geom_size", "jnt_stiffness", "eq_data"} <= set(names)
    unit_ids = {kind: unit_rows(model, kind) for kind in KINDS}
    host = {
        prefix: np.setdiff1d(np.arange(getattr(model, count)), np.concatenate([rows[prefix] for rows in unit_ids.values()]))
        for prefix, count in PREFIXES.items()
    }
    # The world body (0) is no host row of its own: its subtree mass sums the units' too.
    host["body"] = host["body"][host["body"] != 0]
    sim.configure_obstacle(ObstacleParams(kind="none"))  # the biped's own obstacle as every call below leaves it
    host_before = {name: getattr(model, name)[host[name.split("_", 1)[0]]].copy() for name in names}
    rng = np.random.default_rng(2)
    for kind, unit_type in KINDS.items():
        params = unit_type.ranges_type().draw(rng)
        sim.configure_obstacle(ObstacleParams(kind="none"), (kind, params, 0.5))
        fresh = sim.stage.compile({kind: (params, 0.5)})
        rows = unit_ids[kind]
        assert all(rows[prefix].size for prefix in ("body", "jnt", "dof", "geom"))
        for name in names:
            r = rows[name.split("_", 1)[0]]
            assert np.array_equal(getattr(model, name)[r], getattr(fresh, name)[r]), (kind, name)
            assert np.array_equal(getattr(model, name)[host[name.split("_", 1)[0]]], host_before[name]), (kind, name)
        qpos = model.jnt_qposadr[rows["jnt"]]
        for name in ("qpos0", "qpos_spring"):
            assert np.array_equal(getattr(model, name)[qpos], getattr(fresh, name)[qpos]), (kind, name)
        # A model of the biped and this unit alone, element by element by name.
        spec = biped_spec()
        unit_type(params).add_to(spec, 0.5)
        alone = spec.compile()
        alone_rows = unit_rows(alone, kind)
        for prefix, counterpart in (("body", "body_mass"), ("body", "body_inertia"), ("body", "body_pos"),
                                    ("body", "body_invweight0"), ("jnt", "jnt_stiffness"), ("jnt", "jnt_range"),
                                    ("dof", "dof_damping"), ("dof", "dof_frictionloss"), ("dof", "dof_invweight0"),
                                    ("geom", "geom_size"), ("geom", "geom_pos"), ("geom", "geom_contype"),
                                    ("geom", "geom_conaffinity"), ("eq", "eq_active0")):
            np.testing.assert_allclose(
                getattr(model, counterpart)[rows[prefix]], getattr(alone, counterpart)[alone_rows[prefix]],
                rtol=1e-9, atol=1e-12, err_msg=f"{kind} {counterpart}",
            )
        np.testing.assert_array_equal(data.qpos[qpos], model.qpos0[qpos])
        assert sim.obstacle_unit.kind == kind and sim.obstacle_unit.params == params
        assert sim.obstacle_unit.face_x_m(model, data) == pytest.approx(0.5, abs=1e-9)
        for other in KINDS:
            if other != kind:
                geoms = unit_ids[other]["geom"]
                assert np.all(data.geom_xpos[geoms, 0] - model.geom_rbound[geoms] >= 1000.0), other
    sim.configure_obstacle(ObstacleParams(kind="wall", x_m=0.5))
    assert sim.obstacle_unit is None
    for kind, rows in unit_ids.items():
        assert np.all(data.geom_xpos[rows["geom"], 0] - model.geom_rbound[rows["geom"]] >= 1000.0), kind


# --- 6. snapshot and restore with a scripted unit ------------------------------------------------

def _flat(measurements) -> np.ndarray:
    return np.array([np.hstack([np.asarray(value, float).ravel() for value in row]) for row in measurements])


def _replay(env, options, steps_before: int, periods: int, probe):
    """(run after a snapshot, its replay after restore, a run restored with the script's state
    left where the first run ended, the script's state at the snapshot) of ``periods`` control
    periods from a snapshot taken after ``steps_before`` env steps."""
    env.reset(seed=1, options=options)
    for _ in range(steps_before):
        env.step(ZERO)
    sim = env.unwrapped.simulation
    unit = sim.obstacle_unit
    saved = sim.snapshot()
    state = dict(unit.__dict__)
    run = lambda: _flat([(*sim.advance(), *probe(unit, sim.data)) for _ in range(periods)])  # noqa: E731
    first = run()
    sim.restore(saved)
    again = run()
    sim.restore({**saved, "stage": sim.stage.snapshot()})  # the physics restored, the script's state not
    stale = run()
    return first, again, stale, state


def test_a_restored_snapshot_replays_a_scripted_person_and_a_breaking_latch(v3):
    """Mid-episode, a snapshot of the simulation restored replays the next control periods bit
    for bit with a scripted unit: a person stepping back (snapshot between their touch and the
    end of their step: the script's Python state, the touch's time and their base, is restored;
    restoring the physics alone does not replay it) and a latched door whose latch lets go in the
    periods replayed (its state in MjData)."""
    person = {"behaviour": "step_back", "reaction_time_s": 0.3, "step_duration_s": 0.6, "step_length_m": 0.3}
    probe = lambda u, d: (u.stance_x_m(d), u.deflection_m(d))  # noqa: E731
    first, again, stale, state = _replay(v3, {**GAIT, **EXACT, "obstacle_kind": "person", UNIT_PARAMS_OPTION: person}, 12, 100, probe)
    assert state["touched_at_s"] is not None  # touched: the script is reacting at the snapshot
    stance = first[:, -2]
    assert stance[-1] - stance[0] > 0.1  # the step back is under way in the periods replayed
    assert np.array_equal(first, again)
    assert not np.array_equal(first, stale)

    door = {"latch_nm": 2.0, "closer_preload_nm": 1.0, "lever_arm_m": 0.6, "panel_width_m": 0.85}
    probe = lambda u, d: (u.angle_rad(d), u.latched(d))  # noqa: E731
    first, again, _, _ = _replay(v3, {**GAIT, **EXACT, "obstacle_kind": "door", UNIT_PARAMS_OPTION: door}, 6, 100, probe)
    assert first[0, -1] == 1.0 and first[-1, -1] == 0.0 and first[-1, -2] > 0.01  # the latch let go, the door opened
    assert np.array_equal(first, again)


@pytest.mark.xfail(
    strict=True,
    reason=(
        "bug: Simulation.snapshot holds no sensing state (the delay queue, the noise block and the generator's "
        "state, the drift's origin, the impact's time), so under v3's drawn robot a restore does not go on "
        "'exactly as it would have gone on'"
    ),
)
def test_a_restored_snapshot_replays_the_drawn_robot_s_sensing(v3):
    """Under v3's drawn robot (force noise, offset, drift, impact pulse), a snapshot restored
    mid-episode replays the next control periods bit for bit, as on the nominal robot."""
    person = {"behaviour": "step_back", "reaction_time_s": 0.3, "step_duration_s": 0.6, "step_length_m": 0.3}
    probe = lambda u, d: (u.stance_x_m(d),)  # noqa: E731
    first, again, _, _ = _replay(v3, {**GAIT, "obstacle_kind": "person", UNIT_PARAMS_OPTION: person}, 12, 100, probe)
    assert v3.unwrapped.perturbation.force_noise_std_n > 0
    assert np.array_equal(first, again)


# --- 7. the older versions host nothing ----------------------------------------------------------

@pytest.mark.parametrize("env_id", [ENV_ID, ENV_ID_V1, ENV_ID_V2])
def test_the_older_versions_host_no_unit(env_id):
    """v0-v2's model is the biped's file as it was: no unit bodies (no ``door_body``, nothing
    named after a unit kind), as many bodies, geoms and joints as the file compiles to, and no
    stage; v3's holds every unit."""
    env = make(env_id)
    sim = env.unwrapped.simulation
    model = sim.model
    bare = mujoco.MjModel.from_xml_path(asset_path())
    assert sim.stage is None and sim.obstacle_unit is None
    with pytest.raises(KeyError):
        model.body("door_body")
    bodies = [model.body(i).name for i in range(model.nbody)]
    assert not [name for name in bodies if name.startswith(tuple(f"{kind}_" for kind in UNIT_KINDS))]
    assert (model.nbody, model.ngeom, model.njnt, model.neq, model.nq) == (bare.nbody, bare.ngeom, bare.njnt, bare.neq, bare.nq)
    env.close()
    hosting = make(ENV_ID_V3)
    assert all(unit_rows(hosting.unwrapped.model, kind)["body"].size for kind in UNIT_KINDS)
    hosting.close()
