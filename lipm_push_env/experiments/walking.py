"""Walk the biped on flat ground: the loop, its metrics, plots, an optional video, and ``lipm-push walk``.

The loop is :class:`lipm_push_env.sim.simulation.Simulation` with the obstacle parked far away: each
control period it reads the robot's state, asks the controller for commands, runs the physics
for the period (no controller Python inside it) and measures the ZMP from the feet's contact
sensors; this module logs and scores it. ``eval/walk.py`` and the ``walk`` subcommand run
:func:`run` with :func:`add_arguments`.

MuJoCo computes positions, contacts and the COM at the start of each physics step, so after
``mj_step`` they describe the state one timestep before ``data.time``; the log stamps them so
(``Measurement.time_s``) and compares them with the plan at that time.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time
from pathlib import Path

import numpy as np

from lipm_push_env.control.gait import WalkPlan
from lipm_push_env.core.params import GaitParams, ObstacleParams, Params, SimParams
from lipm_push_env.robot.names import ARM_ACTUATORS, CAMERA, LEG_ACTUATORS
from lipm_push_env.sim.rendering import OffscreenRenderer
from lipm_push_env.sim.simulation import PeriodLog, Simulation

from . import plotting

STAND_AFTER_S = 1.0
"""Time simulated after the plan's stop, to see that the robot stays standing."""
_DPI = 90


@dataclasses.dataclass(frozen=True)
class WalkMetrics:
    """The figures of one walk, as written to ``walk.json``."""

    steps_completed: int
    fell: bool
    cog_tracking_rms_m: float
    """RMS of the measured COM x minus the planned COG x, over the whole run."""
    cog_height_rms_m: float
    """RMS of the measured COM height minus the planned one (z_b above the ankles)."""
    min_zmp_margin_m: float
    """Smallest distance from the ZMP to the support interval's nearest edge over all updates."""
    mean_speed_m_s: float
    """COM travel over the walking steps (first lift-off to the last landing) divided by their time."""
    sim_time_s: float
    wall_time_s: float
    """Wall time of the simulation loop (physics, control, ZMP reading), without plots or video."""
    physics_wall_time_s: float
    """Part of ``wall_time_s`` spent in ``mj_step``."""
    control_wall_time_s: float
    """Part of ``wall_time_s`` spent reading the state, in the controller and writing its commands."""
    control_rate_hz: float
    physics_timestep_s: float

    @property
    def real_time_factor(self) -> float:
        return self.sim_time_s / self.wall_time_s

    @property
    def physics_real_time_factor(self) -> float:
        return self.sim_time_s / self.physics_wall_time_s

    @property
    def control_real_time_factor(self) -> float:
        """Simulated time per wall time of physics and controller alone (what a loop without the
        ZMP reading and logging achieves)."""
        return self.sim_time_s / (self.physics_wall_time_s + self.control_wall_time_s)


@dataclasses.dataclass(frozen=True)
class WalkResult:
    metrics: WalkMetrics
    log: dict[str, np.ndarray]
    """One row per control update (:class:`~lipm_push_env.sim.simulation.PeriodLog`): every
    :class:`~lipm_push_env.sim.simulation.Measurement` field, and ``legs_rad`` (n, 6), the measured
    leg angles one timestep after ``time_s`` in the order of ``LEG_ACTUATORS``,
    ``legs_setpoint_rad`` (n, 6), the leg servos' set-points then (the posture commanded), and
    ``arms_rad`` (n, 4)."""
    plan: WalkPlan
    params: dict[str, Params]
    """The parameter sets of the run: gait, servo, arm, sim, tracking."""
    frames: list[np.ndarray]
    """rgb_array video frames, empty unless asked for."""


def simulate_walk(
    n_steps: int,
    gait: GaitParams = GaitParams(),
    *,
    video_fps: float = 0.0,
    video_size: tuple[int, int] = (480, 360),
    **parameter_sets: Params,
) -> WalkResult:
    """Walk ``n_steps`` steps on flat ground from standing, then stop and stand; measure it.

    ``parameter_sets`` are the other sets :class:`~lipm_push_env.sim.simulation.Simulation` takes
    (``servo``, ``arm``, ``sim``, ``tracking``), by keyword; the defaults where not given.

    The run ends :data:`STAND_AFTER_S` after the plan's stop, or when the robot falls (its
    upper body pitches beyond ``tracking.fall_pitch_rad`` or its COM drops more than
    ``tracking.fall_height_drop_m`` below the plan). With ``video_fps`` > 0, rgb frames of the
    side camera are rendered at that rate (headless too: egl or osmesa is picked where there is
    no display and ``MUJOCO_GL`` is unset); their rendering time is not counted in the wall time.
    """
    if n_steps < 0 or n_steps != int(n_steps):
        raise ValueError(f"n_steps must be a whole number >= 0, got {n_steps!r}")
    simulation = Simulation(int(n_steps), gait, **parameter_sets)
    simulation.configure_obstacle(ObstacleParams(kind="none"))
    simulation.reset_standing()
    model, plan, controller, b = simulation.model, simulation.plan, simulation.controller, simulation.biped
    n_updates = math.ceil((plan.end_time_s + STAND_AFTER_S) / controller.period_s)
    log = PeriodLog()
    renderer = OffscreenRenderer(model, video_size[0], video_size[1], CAMERA, depth=False) if video_fps > 0 else None
    frames: list[np.ndarray] = []
    render_wall = 0.0
    fell = False
    start = time.perf_counter()
    for _ in range(n_updates):
        m = simulation.advance()
        data = simulation.data
        log.append(m, legs_rad=data.qpos[b.leg_qpos], legs_setpoint_rad=data.act[b.leg_act], arms_rad=data.qpos[b.arm_qpos])
        if renderer is not None and len(frames) < data.time * video_fps:
            tick = time.perf_counter()
            frames.append(renderer.render(data))
            render_wall += time.perf_counter() - tick
        if m.fell:
            fell = True
            break
    wall = time.perf_counter() - start - render_wall
    if renderer is not None:
        renderer.close()

    timing = {
        "sim_time_s": float(simulation.data.time),
        "wall_time_s": wall,
        "physics_wall_time_s": simulation.physics_wall_s,
        "control_wall_time_s": simulation.control_wall_s,
    }
    series = log.arrays()
    params = {name: simulation.params[name] for name in ("gait", "servo", "arm", "sim", "tracking")}
    metrics = walk_metrics(series, plan, controller.cog_z_m, fell, timing, params["sim"])
    return WalkResult(metrics, series, plan, params, frames)


def walk_metrics(
    log: dict[str, np.ndarray],
    plan: WalkPlan,
    cog_z_m: float,
    fell: bool,
    timing: dict[str, float],
    sim: SimParams,
) -> WalkMetrics:
    """The figures of a walk from its log (:attr:`WalkResult.log`) and plan (see
    :class:`WalkMetrics`); ``timing`` holds the time fields (``sim_time_s`` and the wall times)."""
    t, com_x = log["time_s"], log["com_x_m"]
    planned = plan.sample(t)
    walking = [s for s in plan.steps if s.kind == "walk"]
    t_end = t[-1]
    if walking:
        t0, t1 = walking[0].t_start_s, min(walking[-1].t_end_s, t_end)
        x0, x1 = np.interp([t0, t1], t, com_x)
        speed = float((x1 - x0) / (t1 - t0)) if t1 > t0 else 0.0
    else:
        speed = 0.0
    return WalkMetrics(
        steps_completed=sum(1 for s in walking if s.t_end_s <= t_end + 1e-9),
        fell=bool(fell),
        cog_tracking_rms_m=_rms(com_x - planned.cog_x),
        cog_height_rms_m=_rms(log["com_z_m"] - cog_z_m),
        min_zmp_margin_m=float(np.min(log["zmp_margin_m"])),
        mean_speed_m_s=speed,
        **timing,
        control_rate_hz=sim.control_rate_hz,
        physics_timestep_s=sim.timestep_s,
    )


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(values))))


def write_plots(result: WalkResult, out_dir: Path) -> list[Path]:
    """PNG plots of a walk: COG plan vs measured, ZMP in the support interval, joint angles."""
    log = result.log
    t, com_x, support = log["time_s"], log["com_x_m"], log["support_m"]
    planned = result.plan.sample(t)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []

    fig = plotting.figure(10, 8, layout="tight")
    ax_x, ax_err, ax_z = fig.subplots(3, 1, sharex=True)
    ax_x.plot(t, planned.cog_x, label="plan")
    ax_x.plot(t, com_x, "--", label="measured COM")
    ax_x.set_ylabel("COG x [m]")
    ax_x.legend()
    ax_err.plot(t, 1000 * (com_x - planned.cog_x))
    ax_err.set_ylabel("x error [mm]")
    gait = result.params["gait"]
    ax_z.plot(t, 1000 * (log["com_z_m"] - (gait.ankle_height_m + gait.cog_height_m)))
    ax_z.set_ylabel("height error [mm]")
    ax_z.set_xlabel("time [s]")
    fig.suptitle(f"COG: RMS {1000 * result.metrics.cog_tracking_rms_m:.2f} mm (x), {1000 * result.metrics.cog_height_rms_m:.2f} mm (z)")
    paths.append(plotting.save(fig, out_dir / "cog.png", _DPI))

    fig = plotting.figure(10, 7, layout="tight")
    ax, ax_m = fig.subplots(2, 1, sharex=True, height_ratios=(3, 1))
    ax.fill_between(t, support[:, 0], support[:, 1], color="0.85", label="support (soles in contact)")
    ax.plot(t, planned.zmp_x, label="planned ZMP")
    ax.plot(t, log["zmp_x_m"], lw=0.8, label="measured ZMP")
    ax.set_ylabel("x [m]")
    ax.legend()
    ax_m.plot(t, 1000 * log["zmp_margin_m"])
    ax_m.set_ylabel("margin [mm]")
    ax_m.set_xlabel("time [s]")
    fig.suptitle(f"ZMP: smallest margin {1000 * result.metrics.min_zmp_margin_m:.1f} mm")
    paths.append(plotting.save(fig, out_dir / "zmp.png", _DPI))

    fig = plotting.figure(10, 9, layout="tight")
    axes = fig.subplots(4, 2, sharex=True)
    joint_t = t + result.metrics.physics_timestep_s
    for i, name in enumerate(LEG_ACTUATORS):
        ax = axes[i % 3, i // 3]
        ax.plot(joint_t, log["legs_setpoint_rad"][:, i], label="set-point")
        ax.plot(joint_t, log["legs_rad"][:, i], "--", label="measured")
        ax.set_ylabel(f"{name} [rad]")
    axes[0, 0].legend()
    for i, name in enumerate(ARM_ACTUATORS):
        axes[3, i // 2].plot(joint_t, log["arms_rad"][:, i], label=name)
    for ax in axes[3]:
        ax.set_ylabel("arms [rad]")
        ax.legend()
        ax.set_xlabel("time [s]")
    paths.append(plotting.save(fig, out_dir / "joints.png", _DPI))
    return paths


def write_video(frames: list[np.ndarray], path: Path, fps: float) -> Path:
    """Write rgb frames as an animated GIF (Pillow, which matplotlib brings along)."""
    from PIL import Image

    images = [Image.fromarray(frame) for frame in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0)
    return path


def report(result: WalkResult, n_steps: int) -> dict:
    """The content of ``walk.json``: the metrics, derived rates and every parameter used."""
    m = result.metrics
    return {
        **dataclasses.asdict(m),
        "n_steps": n_steps,
        "real_time_factor": m.real_time_factor,
        "physics_real_time_factor": m.physics_real_time_factor,
        "control_real_time_factor": m.control_real_time_factor,
        "params": {name: dataclasses.asdict(p) for name, p in result.params.items()},
    }


def add_arguments(parser: argparse.ArgumentParser) -> None:
    gait, sim = GaitParams(), SimParams()
    parser.add_argument("--steps", type=int, default=20, help="walking steps (default 20)")
    parser.add_argument("--out", type=Path, default=Path("out/walk"), help="output directory (default out/walk)")
    parser.add_argument("--stride", type=float, default=gait.stride_m, help=f"stride [m] (default {gait.stride_m})")
    parser.add_argument("--period", type=float, default=gait.step_period_s, help=f"step period T [s] (default {gait.step_period_s})")
    parser.add_argument("--cog-height", type=float, default=gait.cog_height_m, help=f"COG height above the ankles [m] (default {gait.cog_height_m})")
    parser.add_argument("--timestep", type=float, default=sim.timestep_s, help=f"physics timestep [s] (default {sim.timestep_s})")
    parser.add_argument("--control-rate", type=float, default=sim.control_rate_hz, help=f"control rate [Hz] (default {sim.control_rate_hz})")
    parser.add_argument("--video", action="store_true", help="also write walk.gif (works headless)")
    parser.add_argument("--video-fps", type=float, default=25.0, help="video frame rate (default 25)")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG plots")


def run(args: argparse.Namespace) -> int:
    gait = GaitParams(stride_m=args.stride, step_period_s=args.period, cog_height_m=args.cog_height)
    sim = SimParams(timestep_s=args.timestep, control_rate_hz=args.control_rate)
    result = simulate_walk(args.steps, gait, sim=sim, video_fps=args.video_fps if args.video else 0.0)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    content = report(result, args.steps)
    (out / "walk.json").write_text(json.dumps(content, indent=2) + "\n")
    written = [out / "walk.json"]
    if not args.no_plots:
        written += write_plots(result, out)
    if result.frames:
        written.append(write_video(result.frames, out / "walk.gif", args.video_fps))
    m = result.metrics
    print(
        f"{m.steps_completed}/{args.steps} steps, fell: {m.fell}; COG RMS {1000 * m.cog_tracking_rms_m:.2f} mm (x) "
        f"{1000 * m.cog_height_rms_m:.2f} mm (z); min ZMP margin {1000 * m.min_zmp_margin_m:.1f} mm; "
        f"{m.mean_speed_m_s:.3f} m/s"
    )
    print(
        f"{m.sim_time_s:.2f} s simulated in {m.wall_time_s:.2f} s wall: x{m.real_time_factor:.0f} real time; "
        f"physics and control x{m.control_real_time_factor:.0f}; physics alone x{m.physics_real_time_factor:.0f} "
        f"({m.control_rate_hz:g} Hz control, {1000 * m.physics_timestep_s:g} ms timestep)"
    )
    print("wrote " + ", ".join(str(p) for p in written))
    return 1 if m.fell else 0

