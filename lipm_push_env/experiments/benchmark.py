"""Speed of a version of ``LipmPush`` against the raw physics it runs: ``lipm-push bench`` and ``eval/benchmark.py``.

All figures come from one run in one process pinned to one core, for the env id given
(``--env-id``; the newest version, :data:`~lipm_push_env.envs.registration.NEWEST_ENV_ID`, by default):

1. env steps per second and the real-time factor (simulated seconds per wall second) of
   ``env.step`` with zero actions, over whole episodes (resets not timed), as ``gymnasium.make``
   returns the environment (its wrappers included);
2. the raw ``mujoco.mj_step`` rate of the same model over the same substeps: a recording pass
   saves MuJoCo's full integration state (warm start included) before every physics call that
   ``env.step`` makes in the same episodes, and a copy of each episode's model as it ran (a reset
   moves the obstacle and sets its mass, friction, damping and spring; ``LipmPush-v1``'s also
   sets the robot's randomised masses, friction and servo strength); the timed pass restores each
   state into its episode's model and repeats exactly that call, so the physics sees the same
   model, contacts and solver work as in the environment;
3. the ratio of the two: what an env step costs per unit of the physics it runs;
4. where the rest of the time goes: a cProfile of the same episodes, grouped by module;
5. for reference, the real-time factor of Gymnasium's Walker2d-v5 and Humanoid-v5 (zero actions,
   resets not timed) measured in the same passes, where Gymnasium's MuJoCo environments import;
6. the real-time factor over Walker2d-v5's in the same pass (the median over passes), and scaled
   to the target's reference machine: that ratio times :data:`TARGET_REAL_TIME_FACTOR`, the
   real-time factor Walker2d-v5 had on the machine where the target was set.

Each timed pass is repeated (``--repeats``): the rates are the fastest pass's, as ``timeit``
does (a shared machine only ever slows a pass down); the env.step / physics ratio is the median
of the passes' own ratios, each pass's env.step timed right before its physics replay and the
reference envs right after it. The reference envs matter because the machine's speed drifts: on
the project's 2-core machine Walker2d-v5 ran at ~80x real time on one day and ~40x on another,
and every absolute figure here moves with it; the scaled real-time factor (the median over
passes of each pass's own ratio to Walker2d-v5, times 80) does not, or much less.

Targets (:data:`TARGETS`, printed with the figures). ``LipmPush-v0``: a real-time factor of at
least :data:`TARGET_REAL_TIME_FACTOR` (what Gymnasium's Walker2d-v5, with no controller inside
it, reached on the project's machine when the target was set; Humanoid-v5 reached ~67), absolute
and scaled (i.e. at least Walker2d-v5's in the same pass), and env.step at most
:data:`TARGET_STEP_OVER_PHYSICS` times its raw physics. ``LipmPush-v1``: env.step at most
:data:`TARGET_STEP_OVER_PHYSICS` times its raw physics and a real-time factor at least 1.2 times
Walker2d-v5's in the same pass (no absolute target: the machine's speed moves it).
``LipmPush-v2``: v1's, and env.step at most 1.1 times v1's in the same run; ``LipmPush-v3``:
v1's, and env.step at most 1.15 times v2's in the same run.
"""

from __future__ import annotations

import argparse
import copy
import cProfile
import dataclasses
import json
import os
import platform
import pstats
import re
import statistics
import time
from collections import defaultdict
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np

from lipm_push_env.envs.registration import ENV_ID, ENV_ID_V1, ENV_ID_V2, ENV_ID_V3, NEWEST_ENV_ID, make
from lipm_push_env.experiments.arguments import count

TARGET_REAL_TIME_FACTOR = 80.0
TARGET_STEP_OVER_PHYSICS = 2.0
REFERENCE_ENVS = ("Walker2d-v5", "Humanoid-v5")
"""Gymnasium's MuJoCo envs timed beside the benchmarked env for scale."""
SCALE_ENV = REFERENCE_ENVS[0]
"""The reference env whose real-time factor was :data:`TARGET_REAL_TIME_FACTOR` where the target was set."""


@dataclasses.dataclass(frozen=True)
class Targets:
    """What an env id's figures must reach."""

    step_over_physics_max: float
    """env.step's time over its raw physics' (median over passes), at most."""
    over_scale_env_min: float
    """The real-time factor over :data:`SCALE_ENV`'s in the same pass (median over passes), at least."""
    real_time_factor_min: float | None = None
    """The absolute real-time factor (fastest pass), at least; None: no absolute target."""
    compared_with: str | None = None
    """Another env id whose env.step this one's is timed against in the same run (alternate passes)."""
    over_compared_max: float | None = None
    """env.step's time per step over the compared env's (median over the alternate passes), at most."""


TARGETS = {
    ENV_ID: Targets(TARGET_STEP_OVER_PHYSICS, 1.0, TARGET_REAL_TIME_FACTOR),
    ENV_ID_V1: Targets(TARGET_STEP_OVER_PHYSICS, 1.2),
    ENV_ID_V2: Targets(TARGET_STEP_OVER_PHYSICS, 1.2, compared_with=ENV_ID_V1, over_compared_max=1.1),
    ENV_ID_V3: Targets(TARGET_STEP_OVER_PHYSICS, 1.2, compared_with=ENV_ID_V2, over_compared_max=1.15),
}
"""Each registered env id's targets (the ``--env-id`` choices)."""


@dataclasses.dataclass(frozen=True)
class LoopSplit:
    """env.step's wall time inside the loop, split as :class:`~lipm_push_env.sim.simulation.Simulation`
    clocks it (its ``physics_wall_s`` and ``control_wall_s``) [s]. The physics here is the
    episodes' own ``mj_step`` calls, between which the Python runs; the replay of the same calls
    back to back (:attr:`BenchResult.physics_wall_s`, the targets' measure) runs with warmer caches."""

    physics_s: float
    """In ``mj_step`` (and the few lines between a period's two calls)."""
    control_periods_s: float
    """The rest of each control period: sensing, controller, commands, observers, checks."""
    env_s: float
    """The rest of env.step: action, outcome, reward, observation, info, Gymnasium's wrappers."""


@dataclasses.dataclass(frozen=True)
class BenchResult:
    env_steps: int
    sim_time_s: float
    step_wall_s: float
    """Wall time inside env.step (resets excluded), the fastest pass [s]."""
    physics_calls: int
    physics_steps: int
    """Physics timesteps those calls ran (a call runs ``nstep`` of them)."""
    physics_wall_s: float
    """Wall time of the same mj_step calls, replayed, the fastest pass [s]."""
    pass_walls_s: tuple[tuple[float, float], ...]
    """(env.step, replayed physics) wall times of each pass, the two timed back to back [s]."""
    components: dict[str, float]
    """Share of the profiled step time per part of the step, callees included."""
    profile: dict[str, float]
    """Share of the profiled step time per group's own time (module, or the C function called)."""
    reference_passes: dict[str, tuple[float, ...]] = dataclasses.field(default_factory=dict)
    """Real-time factor of each of :data:`REFERENCE_ENVS` in each pass, timed right after that
    pass's env.step and physics (absent where Gymnasium's MuJoCo envs do not import)."""
    env_id: str = ENV_ID
    """The env benchmarked, one of :data:`TARGETS`."""
    machine: str = ""
    """The CPU and its numpy dispatch level (:func:`machine`): the ratios depend on them (README, Speed)."""
    loop_split: LoopSplit | None = None
    """The fastest pass's env.step time, split inside the loop (None: not measured)."""

    @property
    def targets(self) -> Targets:
        return TARGETS[self.env_id]

    @property
    def references(self) -> dict[str, float]:
        """Each reference env's real-time factor, the fastest pass's."""
        return {env_id: max(rates) for env_id, rates in self.reference_passes.items()}

    @property
    def over_scale_env(self) -> float | None:
        """The median over passes of each pass's real-time factor over :data:`SCALE_ENV`'s in the
        same pass (None without the reference)."""
        rates = self.reference_passes.get(SCALE_ENV)
        if not rates:
            return None
        own = (self.sim_time_s / step for step, _ in self.pass_walls_s)
        return statistics.median(mine / ref for mine, ref in zip(own, rates))

    @property
    def scaled_real_time_factor(self) -> float | None:
        """The real-time factor on a machine where :data:`SCALE_ENV` runs at
        :data:`TARGET_REAL_TIME_FACTOR`: :attr:`over_scale_env` times it (None without the reference)."""
        ratio = self.over_scale_env
        return None if ratio is None else TARGET_REAL_TIME_FACTOR * ratio

    @property
    def steps_per_s(self) -> float:
        return self.env_steps / self.step_wall_s

    @property
    def real_time_factor(self) -> float:
        return self.sim_time_s / self.step_wall_s

    @property
    def physics_real_time_factor(self) -> float:
        return self.sim_time_s / self.physics_wall_s

    @property
    def step_over_physics(self) -> float:
        """The median over passes of each pass's env.step time over its own physics replay: the two
        run back to back, so a machine that slows down for a while slows both."""
        return statistics.median(step / physics for step, physics in self.pass_walls_s)

    def as_json(self) -> dict:
        return {
            **dataclasses.asdict(self),
            "steps_per_s": self.steps_per_s,
            "real_time_factor": self.real_time_factor,
            "physics_real_time_factor": self.physics_real_time_factor,
            "step_over_physics": self.step_over_physics,
            "references": self.references,
            "over_scale_env": self.over_scale_env,
            "scaled_real_time_factor": self.scaled_real_time_factor,
            "targets": dataclasses.asdict(self.targets),
        }


def pin_to_one_core() -> int | None:
    """Run this process on one core (the first it may use); return it, or None where unsupported."""
    if not hasattr(os, "sched_setaffinity"):
        return None
    core = min(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {core})
    return core


def zero_action_episodes(
    env: gym.Env, seeds: range, profiler: cProfile.Profile | PhysicsRecorder | None = None
) -> tuple[int, float, float, LoopSplit]:
    """Zero-action episodes; (env steps, simulated time, wall time inside step, that time's
    :class:`LoopSplit`). ``profiler`` (anything with ``enable()`` and ``disable()``: a cProfile
    profiler, a :class:`PhysicsRecorder`, scripts/instruction_count.py's bytecode counter) is
    enabled around the steps only, as the timing is."""
    action = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)
    steps, wall = 0, 0.0
    physics = control = 0.0
    for seed in seeds:
        env.reset(seed=seed)
        simulation = env.unwrapped.simulation
        physics_0, control_0 = simulation.physics_wall_s, simulation.control_wall_s
        done = False
        while not done:
            if profiler is not None:
                profiler.enable()
            tick = time.perf_counter()
            _, _, terminated, truncated, _ = env.step(action)
            wall += time.perf_counter() - tick
            if profiler is not None:
                profiler.disable()
            steps += 1
            done = terminated or truncated
        physics += simulation.physics_wall_s - physics_0
        control += simulation.control_wall_s - control_0
    return steps, steps * env.unwrapped.dt, wall, LoopSplit(physics, control, wall - physics - control)


def step_time_ratio(env_id: str, other_id: str, seeds: range, passes: int) -> list[float]:
    """Each pass's wall time per env step of ``env_id`` over ``other_id``'s, the two timed in
    alternate passes over the same seeds' zero-action episodes (which one goes first alternates)."""
    envs = {name: make(name) for name in (env_id, other_id)}
    try:
        for env in envs.values():
            zero_action_episodes(env, range(seeds.start, seeds.start + 1))  # warm-up: the cached start
        ratios = []
        for index in range(passes):
            per_step = {}
            for name in (env_id, other_id) if index % 2 == 0 else (other_id, env_id):
                steps, _, wall, _ = zero_action_episodes(envs[name], seeds)
                per_step[name] = wall / steps
            ratios.append(per_step[env_id] / per_step[other_id])
        return ratios
    finally:
        for env in envs.values():
            env.close()


def reference_real_time_factor(env: gym.Env, steps: int = 2000) -> float:
    """Real-time factor of a reference env's env.step with zero actions over ``steps`` steps from
    ``reset(seed=0)``, resets not timed."""
    action = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)
    env.reset(seed=0)
    wall = 0.0
    for _ in range(steps):
        tick = time.perf_counter()
        _, _, terminated, truncated, _ = env.step(action)
        wall += time.perf_counter() - tick
        if terminated or truncated:
            env.reset()
    return steps * env.unwrapped.dt / wall


def _reference_envs(steps: int) -> dict[str, gym.Env]:
    """The reference envs that make here (none for ``steps`` 0)."""
    envs = {}
    for env_id in REFERENCE_ENVS if steps > 0 else ():
        try:
            envs[env_id] = gym.make(env_id)
        except (ImportError, gym.error.Error) as error:  # Gymnasium's MuJoCo envs need imageio
            gym.logger.warn(f"bench: {env_id} not measured ({error})")
    return envs


STATE = mujoco.mjtState.mjSTATE_INTEGRATION
"""What the recording saves before each physics call: everything ``mj_step`` reads from MjData
(time, qpos, qvel, act, warm start, controls, applied forces, active equalities, mocap, user data)."""
_MJ_STEP = mujoco.mj_step
"""MuJoCo's own mj_step, which the recorder stands in for while enabled."""


class PhysicsRecorder:
    """The physics that an env's steps run, call by call, to replay it (enabled around each
    env.step, as a profiler is).

    :attr:`models` holds a copy of the env's model per episode, taken at its first step: a reset
    changes the model (the obstacle; the randomised robot in ``LipmPush-v1``) and nothing within
    an episode does (tests replay every call bit for bit). :attr:`calls` holds, for every
    ``mj_step`` call on the env's model while enabled, (index into :attr:`models`, the integration
    state before it, its ``nstep``, the model's ``opt.disableflags`` during it: the simulation
    skips the sensors in all but a period's last timestep).
    """

    def __init__(self, env: gym.Env):
        self._env = env.unwrapped
        self._model = self._env.model
        self._size = mujoco.mj_stateSize(self._model, STATE)
        self.models: list[mujoco.MjModel] = []
        self.calls: list[tuple[int, np.ndarray, int, int]] = []

    def enable(self) -> None:
        if self._env.steps == 0:  # an episode's first step: its model as the reset left it
            self.models.append(copy.copy(self._model))
        mujoco.mj_step = self._recording_step

    def disable(self) -> None:
        mujoco.mj_step = _MJ_STEP

    def _recording_step(self, m, d, nstep=1):
        if m is self._model:
            state = np.empty(self._size)
            mujoco.mj_getState(m, d, state, STATE)
            self.calls.append((len(self.models) - 1, state, nstep, int(m.opt.disableflags)))
        _MJ_STEP(m, d, nstep=nstep)


def record_physics(env: gym.Env, seeds: range) -> PhysicsRecorder:
    """The physics of ``env.step`` over the episodes of ``seeds``, recorded."""
    recorder = PhysicsRecorder(env)
    try:
        zero_action_episodes(env, seeds, recorder)
    finally:
        recorder.disable()
    return recorder


def replay_physics(recording: PhysicsRecorder) -> float:
    """Wall time of the recorded mj_step calls, each from its recorded state in its episode's model
    with its recorded disable flags (state restores not timed)."""
    datas = [mujoco.MjData(model) for model in recording.models]
    wall = 0.0
    for episode, state, nstep, flags in recording.calls:
        model, data = recording.models[episode], datas[episode]
        mujoco.mj_setState(model, data, state, STATE)
        model.opt.disableflags = flags
        tick = time.perf_counter()
        mujoco.mj_step(model, data, nstep)  # positional, as the simulation calls it (a keyword costs ~0.5 us)
        wall += time.perf_counter() - tick
    return wall


def _group(filename: str, name: str) -> str:
    """A profile entry's group: the MuJoCo function for MuJoCo's C calls, else the module's file."""
    if filename == "~":
        # C functions appear as "<built-in method mujoco._functions.mj_step>", "<method 'get' of 'dict' objects>"
        function = name.strip("<>").removeprefix("built-in method ")
        return f"mujoco.{function.split('.')[-1]}" if function.startswith("mujoco") else f"builtins: {function}"
    path = Path(filename)
    return path.name if "lipm_push_env" in path.parts else f"{path.parent.name}/{path.name}"


COMPONENTS = (
    ("physics: mujoco.mj_step", "~", "<built-in method mujoco._functions.mj_step>"),
    ("controller.step", "controller.py", "step"),
    ("observers: ReactionForceObserver.update", "observer.py", "update"),
    ("Simulation.measure (ZMP, contacts, fall, hand; once per env step)", "simulation.py", "measure"),
    ("Simulation's checks of the other periods (ZMP margin, contacts, fall)", "simulation.py", "_check"),
    ("Simulation.sense (RobotState)", "simulation.py", "sense"),
    ("controller.status", "controller.py", "status"),
    ("env: observation (orbital energies included)", "observations.py", "observe"),
    ("env: action to residual", "actions.py", "residual"),
    ("env: info dict", "env.py", "_info"),
)
"""The parts of an env step, each timed with its callees: (label, file name, function name)."""
WITHIN = (
    ("  of which re-plans on a changed residual (v1)", "controller.py", "_on_residual_change"),
    ("  of which Sensing.sense: delay, noise, bias (v1)", "randomize.py", "sense"),
    ("  of which the obstacle's response entries (v1)", "observations.py", "response_values"),
)
"""Parts of the :data:`COMPONENTS` above them (the controller's step, Simulation.sense, the
observation) that ``LipmPush-v1`` adds, reported beside them and not counted twice."""


def profile_episodes(env: gym.Env, seeds: range) -> tuple[dict[str, float], dict[str, float]]:
    """Where env.step's time goes: (share of each of :data:`COMPONENTS` with its callees, the rest
    named "the rest", then each of :data:`WITHIN`; share of each group's own time, largest first)."""
    profiler = cProfile.Profile()
    zero_action_episodes(env, seeds, profiler)
    stats = pstats.Stats(profiler).stats
    groups: dict[str, float] = defaultdict(float)
    inclusive: dict[str, float] = defaultdict(float)
    for (filename, _, name), (_, _, own, cumulative, _) in stats.items():
        groups[_group(filename, name)] += own
        for label, file, function in COMPONENTS + WITHIN:
            if name == function and Path(filename).name == file:
                inclusive[label] += cumulative
    total = sum(groups.values())
    components = {label: inclusive[label] / total for label, _, _ in COMPONENTS}
    components["the rest: env.step itself, reward, Gymnasium's wrappers"] = 1.0 - sum(components.values())
    components.update((label, inclusive[label] / total) for label, _, _ in WITHIN)
    own = dict(sorted(((k, v / total) for k, v in groups.items()), key=lambda kv: -kv[1]))
    return components, own


def measure(
    episodes: int = 20, seed: int = 0, repeats: int = 5, reference_steps: int = 2000, env_id: str = ENV_ID, **env_kwargs
) -> BenchResult:
    """The figures of the module docstring for ``env_id`` over ``episodes`` zero-action episodes
    (seeds from ``seed``), each timing the fastest of ``repeats`` passes; ``reference_steps`` per
    reference env (0: none)."""
    if env_id not in TARGETS:
        raise ValueError(f"env_id must be one of {tuple(TARGETS)}, got {env_id!r}")
    env = make(env_id, **env_kwargs)
    references = _reference_envs(reference_steps)
    try:
        seeds = range(seed, seed + episodes)
        zero_action_episodes(env, range(seed, seed + 1))  # warm-up: the cached start, first-call costs
        recording = record_physics(env, seeds)
        passes = []
        splits = []
        reference_passes: dict[str, list[float]] = {reference: [] for reference in references}
        for _ in range(repeats):
            steps, sim_time, step_wall, split = zero_action_episodes(env, seeds)
            splits.append(split)
            passes.append((step_wall, replay_physics(recording)))
            for name, reference in references.items():
                reference_passes[name].append(reference_real_time_factor(reference, reference_steps))
        components, profile = profile_episodes(env, seeds)
    finally:
        env.close()
        for reference in references.values():
            reference.close()
    return BenchResult(
        steps, sim_time, min(step for step, _ in passes), len(recording.calls), sum(call[2] for call in recording.calls),
        min(physics for _, physics in passes), tuple(passes), components, profile,
        {name: tuple(rates) for name, rates in reference_passes.items()}, env_id, machine(),
        splits[min(range(repeats), key=lambda i: passes[i][0])],
    )


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo``; elsewhere what :func:`platform.processor` says)."""
    try:
        cpuinfo = Path("/proc/cpuinfo").read_text(encoding="utf-8")
    except OSError:
        return platform.processor() or "unknown"
    match = re.search(r"^model name\s*:\s*(.+)$", cpuinfo, re.MULTILINE)
    return match.group(1).strip() if match else platform.processor() or "unknown"


def numpy_dispatch_level() -> str:
    """The highest of numpy's x86-64 dispatch levels this CPU has (``X86_V4``: AVX-512), or
    ``baseline`` (another architecture, or a numpy that does not say)."""
    try:
        from numpy._core._multiarray_umath import __cpu_features__ as features
    except ImportError:
        return "baseline"
    levels = [level for level in ("X86_V2", "X86_V3", "X86_V4") if features.get(level)]
    return levels[-1] if levels else "baseline"


def machine() -> str:
    """``<CPU model>, <n> CPUs, numpy <dispatch level>``: what decides how the Python and the
    physics share a step (an AVX-512 Xeon and an AVX2 EPYC trade the two speed targets)."""
    return f"{cpu_model()}, {os.cpu_count()} CPUs, numpy {numpy_dispatch_level()}"


def report(result: BenchResult, top: int = 12) -> str:
    """The figures as printed by ``lipm-push bench``."""
    r, targets = result, result.targets
    met = lambda ok: "met" if ok else "MISSED"  # noqa: E731
    absolute = targets.real_time_factor_min
    lines = [
        f"{r.env_id}, zero actions: {r.env_steps} env steps, {r.sim_time_s:.1f} s simulated"
        + (f" (machine: {r.machine})" if r.machine else ""),
        f"  env.step:          {r.steps_per_s:8.0f} steps/s, real-time factor {r.real_time_factor:6.1f}"
        + ("" if absolute is None else f" (target >= {absolute:g}: {met(r.real_time_factor >= absolute)})"),
        f"  raw mj_step:       {r.physics_real_time_factor:8.0f}x real time "
        f"({r.physics_calls} calls, {r.physics_steps} timesteps, {1e6 * r.physics_wall_s / r.physics_steps:.1f} us each)",
        f"  env.step / physics: {r.step_over_physics:6.2f}x (target <= {targets.step_over_physics_max:g}x: "
        f"{met(r.step_over_physics <= targets.step_over_physics_max)})",
    ]
    lines += [
        f"  {env_id} in this run: real-time factor {rtf:6.1f} ({r.env_id} is {r.real_time_factor / rtf:.2f}x as fast)"
        for env_id, rtf in r.references.items()
    ]
    ratio = r.over_scale_env
    if ratio is not None:
        ok = ratio >= targets.over_scale_env_min
        lines += [
            f"  over {SCALE_ENV} in the same pass (median over passes): {ratio:5.2f}x "
            f"(target >= {targets.over_scale_env_min:g}x: {met(ok)})",
            f"  scaled to {SCALE_ENV} at {TARGET_REAL_TIME_FACTOR:g}x (the target's machine): real-time factor "
            f"{r.scaled_real_time_factor:6.1f} (target >= {TARGET_REAL_TIME_FACTOR * targets.over_scale_env_min:g}: {met(ok)})",
        ]
    split = r.loop_split
    if split is not None:
        per_step = 1e6 / r.env_steps
        lines.append(
            f"  inside the loop, fastest pass, per env step: physics {split.physics_s * per_step:.0f} us "
            f"({split.physics_s / r.physics_wall_s:.2f}x its replay), control periods' Python "
            f"{split.control_periods_s * per_step:.0f} us, the env's own {split.env_s * per_step:.0f} us"
        )
    lines += [
        "  where env.step's time goes (cProfile, which inflates Python's share), by part, callees included:",
    ]
    lines += [f"    {share:6.1%}  {label}" for label, share in r.components.items()]
    lines.append(f"  by own time, top {top} (module, or the C function called):")
    lines += [f"    {share:6.1%}  {group}" for group, share in list(r.profile.items())[:top]]
    return "\n".join(lines)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--env-id", choices=tuple(TARGETS), default=NEWEST_ENV_ID, help="the env to benchmark (the targets depend on it)"
    )
    parser.add_argument("--episodes", type=count(1), default=20, help="zero-action episodes per measurement (default 20)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the first episode (default 0)")
    parser.add_argument("--json", type=Path, help="also write the figures to this JSON file")
    parser.add_argument("--top", type=int, default=12, help="profile groups to print (default 12)")
    parser.add_argument("--repeats", type=count(1), default=5, help="timed passes per figure, the fastest kept (default 5)")
    parser.add_argument(
        "--reference-steps", type=count(0), default=2000,
        help=f"env steps of each of {', '.join(REFERENCE_ENVS)} timed for scale (default 2000; 0: none)",
    )


def run(args: argparse.Namespace) -> int:
    core = pin_to_one_core()
    print(f"pinned to core {core}" if core is not None else "could not pin to one core on this platform")
    result = measure(args.episodes, args.seed, args.repeats, args.reference_steps, args.env_id)
    print(report(result, args.top))
    targets = TARGETS[args.env_id]
    if targets.compared_with is not None:
        ratios = step_time_ratio(args.env_id, targets.compared_with, range(args.seed, args.seed + args.episodes), args.repeats)
        ratio = statistics.median(ratios)
        met = "met" if ratio <= targets.over_compared_max else "MISSED"
        print(f"  env.step per step over {targets.compared_with}'s, alternate passes: {ratio:.3f}x (median of "
              f"{', '.join(f'{r:.3f}' for r in ratios)}; target <= {targets.over_compared_max:g}x: {met})")
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result.as_json(), indent=2) + "\n")
        print(f"wrote {args.json}")
    return 0
