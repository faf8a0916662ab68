"""The paper's section-5 experiment in the MuJoCo simulation, four cases, figures and a table.

The robot stands until 2 s, then walks with stride 0.1 m and T = 1.0 s (:class:`~lipm_push_env.core.params.GaitParams`'
defaults). A wall is placed where the front of the hand is :attr:`Experiment.touch_time_s` into a
free walk, so the reaction-force observer feels the contact at about 4.55 s, 0.55 s into a step.
The hand reaches 0.1 m ahead of the front surface (``ArmParams.hand_ahead_of_front_m``), so eq. 20
gives ``k_arm = f_max / 0.1 m = 150 N/m`` with f_max = 15 N and l_r = 0.20 m (:class:`~lipm_push_env.core.params.PushParams`'
defaults), as in the paper's Fig. 7. Four cases run in one call of :func:`reproduce`:

===============  ==============================================================================
``wall``         the paper's experiment: the arm spring of eq. 20 and the eq. 29 stopping step.
``board``        the same against the paper's actual obstacle, an aluminium board that bent: a
                 plate of ``scenarios.BOARD_MASS_KG`` (2 kg) on a spring of
                 :attr:`Experiment.board_stiffness_n_m`, damped at 20% of critical, its rest face
                 where the wall's is (:func:`~lipm_push_env.envs.scenarios.obstacle_params`, the board
                 of ``LipmPush-v1``).
``sliding_box``  a light box on the floor (Coulomb friction) where the wall was: it gives way and
                 the controller should walk on while pushing it (eqs. 31-32).
``wall_no_arm``  the wall with ``PushParams(use_arm_force=False)``: only the walking trajectory
                 changes to stop (eq. 29 with k = 0, the capture point), as the paper's
                 introduction describes the usual approach; it shows what the arm force buys.
===============  ==============================================================================

Which board stiffness. The paper's board "was bent mechanically" under a push of 5-10 N, visibly,
so by millimetres to centimetres: 500-10000 N/m. The controller takes a hand that travels more
than ``PushParams.obstacle_motion_threshold_m`` (5 mm) beyond the point it touched for an obstacle
that gives way and walks on into it (push-through, eqs. 31-32), so only a board that yields less
than that before the robot stops can be stopped at: at the paper's contact (0.55 s into a step)
boards of 2200 N/m and stiffer are held (the hand travels 4.8 mm at 2200 N/m); at 1800-2000 N/m
the hand passes the threshold, the COG cannot walk on and the stop is finished with the arms as a
spring about their pre-contact posture; boards of 1700 N/m and softer are pushed through and
collided with. The default, 3000 N/m, the stiff end of ``LipmPush-v1``'s board range
(300-3000 N/m), bends by 3.4 mm under the ~10 N it gets (the hand travels 3.5 mm): millimetres,
visible, and clear of the threshold. ``--board-stiffness`` runs another.

Definitions of the reported figures (:func:`case_results`; times in s, lengths in m, forces in N):

- ``contact_time_s``: the controller's contact time (``BipedController.contact_time_s``).
- ``modified_stride_m``: landing x of the contact step minus its stance x
  (``plan.steps[contact_step_index]``), the paper's 0.077 m.
- ``stop_time_s``: the first logged time after which the COG speed stays below
  :attr:`Experiment.rest_speed_m_s` to the end; null when it is not below it at the end.
- ``final_gap_m``: the obstacle's (a board's: its deflected) rear face x minus the front surface's x (site
  ``front_surface``) at the end; ``cog_travel_after_contact_m``: the COG's final x minus its x at
  contact. (The paper's "stopped about 0.1 m short of the obstacle" does not say from which point
  of the robot; its hand touched 0.1 m ahead of the front surface.)
- ``final_orbital_energy``: eq. 24 with the final measured COG state relative to the final stance
  ankle (measured; the mean of both ankles in double support), the spring anchored at the COG of
  the contact (``status.spring_anchor_x_m``) and ``k = stop_plan.k_n_m`` (eq. 13 where k = 0, the
  no-arm case, and where no contact happened: :func:`~lipm_push_env.core.lipm.walking_orbital_energy`). After a
  push-through the spring is no longer what the controller models; the value is still computed so.
- ``final_push_force_n`` / ``max_push_force_n``: the hands' true push on the obstacle (contact
  forces) at the end / over the run; ``final_push_force_est_n``: the observer's estimate.
- ``obstacle_travel_m`` / ``max_obstacle_travel_m``: the obstacle's rear face x minus its
  initial x at the end / the largest over the run (a board's deflection);
  ``max_hand_travel_m``: the largest x of the hands' front beyond where it first felt the
  obstacle (``status.contact_hand_x_m``) after contact, the figure the controller compares with
  ``obstacle_motion_threshold_m`` (null without contact).
- ``min_zmp_margin_m``: the smallest distance of the measured ZMP inside the support interval of
  the soles in contact over the run (negative outside, null if a moment had no foot loaded).
- ``collided``: a robot geom other than the hands touched the obstacle at some control update.
- ``fell`` / ``stopped``: the fall criterion of :class:`~lipm_push_env.core.params.TrackingParams` / at rest at the end
  (a stop time exists) without fall or collision.
- ``steps_after_contact``: completed single-support steps after the contact step (plan steps with
  index > ``contact_step_index`` that end by the final time); ``forward_steps_after_contact``
  counts those that land ahead of their stance foot, the rest being the feet-together stance
  (the rear foot joining the front one); ``feet_together_at_end`` says how the run ended.
- ``step_change``: ``controller.step_change``, the COG state at the step change (``x``, ``v``,
  eqs. 22-23), ``l_rest``, ``k``, ``z_b``, ``m`` and eq. 29's ``l_stop``, with the contact state
  it started from (``x_c``, ``v_c``) beside the measured one.

``push_comparison`` (in the board's object of ``results.json``, :func:`push_comparison`): the
board's steady (final) push beside the paper's ~5 N and the wall's, with the board's deflection.

Non-finite figures (no contact, no rest) are written as JSON null. :func:`write_outputs` writes
``results.json`` (one object per case), ``results.md`` (the paper's numbers beside the
simulation's, the acceptance checks), ``experiment.json`` (the settings and wall time) and
PNG figures like the paper's Figs. 7, 9, 10, 11 and 12.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time
from pathlib import Path

import numpy as np

from lipm_push_env.control.controller import Mode
from lipm_push_env.control.gait import DOUBLE, StepRecord
from lipm_push_env.core import lipm
from lipm_push_env.core.params import ObstacleParams, Params, PushParams, bounded
from lipm_push_env.envs.scenarios import Scenario, obstacle_params
from lipm_push_env.robot.names import SIDES
from lipm_push_env.sim.simulation import PeriodLog, Simulation

from . import plotting

CASES = ("wall", "board", "sliding_box", "wall_no_arm")

PAPER = {
    "contact_time_s": 4.55,
    "modified_stride_m": 0.077,
    "stop_time_s": 6.0,
    "final_gap_m": 0.1,
    "final_orbital_energy": 0.0015,
    "final_push_force_n": 5.0,
}
"""The paper's section-5 numbers (approximate where it says "about")."""

STRIDE_TOLERANCE_M = 0.01
"""How close to the paper's 0.077 m the wall case's modified stride must be."""
CONTACT_TOLERANCE_S = 0.1
"""How close to the paper's 4.55 s the wall case's contact must be."""
MIN_STEPS_PUSHING = 3
"""Steps after contact the sliding box case must walk on for."""
_DPI = 100


@dataclasses.dataclass(frozen=True)
class Experiment(Params):
    """Settings of the section-5 reproduction (the gait, arm and push use their defaults)."""

    n_steps: int = bounded(8, ge=1, doc="walking steps of the plan before it stops (enough to walk on through the run)")
    duration_s: float = bounded(10.0, gt=0, doc="simulated time of each case [s]")
    touch_time_s: float = bounded(4.53, gt=0, doc="time into the free walk at which the hand's front is where the wall goes; the observer feels it ~0.02 s later [s]")
    box_mass_kg: float = bounded(1.5, gt=0, doc="mass of the sliding box [kg]")
    box_friction: float = bounded(0.1, gt=0, doc="Coulomb friction coefficient of the sliding box on the floor (dimensionless)")
    board_stiffness_n_m: float = bounded(3000.0, gt=0, doc="spring of the board about its rest place (see the module docstring for why 3000) [N/m]")
    rest_speed_m_s: float = bounded(0.01, gt=0, doc="COG speed below which the robot is at rest [m/s]")

    def __post_init__(self) -> None:
        super().__post_init__()
        if not self.touch_time_s < self.duration_s:
            raise ValueError(
                f"Experiment.touch_time_s ({self.touch_time_s!r}) must be < duration_s ({self.duration_s!r}): "
                "the contact must happen within the run"
            )


@dataclasses.dataclass(frozen=True)
class CaseRun:
    """A finished case: its settings, log and the simulation as it ended."""

    name: str
    obstacle: ObstacleParams
    push: PushParams
    log: dict[str, np.ndarray]
    """One row per control update (world frame unless named otherwise; see
    :class:`~lipm_push_env.sim.simulation.PeriodLog`): every :class:`~lipm_push_env.sim.simulation.Measurement`
    field, the controller's ``mode``, ``push_force_cmd_n`` and ``hand_front_x_m`` after the update, ``base_x_m`` (the
    pelvis, root body, x), ``front_x_m`` (the front surface's x, site ``front_surface``) and
    ``ankle_x_m`` (n, 2), the measured ankle x of the (left, right) legs."""
    sim: Simulation


def case_settings(name: str, wall_x_m: float, experiment: Experiment) -> tuple[ObstacleParams, PushParams]:
    """Obstacle and push parameters of one of :data:`CASES`."""
    if name == "wall":
        return ObstacleParams(kind="wall", x_m=wall_x_m), PushParams()
    if name == "board":
        return obstacle_params(Scenario(obstacle_kind="board", stiffness_n_m=experiment.board_stiffness_n_m), wall_x_m), PushParams()
    if name == "sliding_box":
        box = ObstacleParams(kind="sliding", x_m=wall_x_m, mass_kg=experiment.box_mass_kg, friction=experiment.box_friction)
        return box, PushParams()
    if name == "wall_no_arm":
        return ObstacleParams(kind="wall", x_m=wall_x_m), PushParams(use_arm_force=False)
    raise ValueError(f"case must be one of {CASES}, got {name!r}")


def wall_position(experiment: Experiment = Experiment()) -> float:
    """World x of the hand's front at ``touch_time_s`` of a walk without obstacle (deterministic)."""
    sim = Simulation(experiment.n_steps)
    sim.configure_obstacle(ObstacleParams(kind="none"))
    sim.reset_standing()
    sim.run_until(experiment.touch_time_s)
    return sim.hand_front_x()


def run_case(name: str, wall_x_m: float, experiment: Experiment = Experiment()) -> CaseRun:
    """Run one case for ``duration_s`` (or until the robot falls), logging every control update."""
    obstacle, push = case_settings(name, wall_x_m, experiment)
    sim = Simulation(experiment.n_steps, push=push)
    sim.configure_obstacle(obstacle)
    sim.reset_standing()
    log = PeriodLog(status_fields=("mode", "push_force_cmd_n", "hand_front_x_m"))
    b = sim.biped
    while sim.data.time < experiment.duration_s - 1e-9:
        m = sim.advance()
        data, controller = sim.data, sim.controller
        log.append(
            m, controller.status,
            base_x_m=float(data.xpos[b.root_body, 0]), front_x_m=float(data.site_xpos[b.front_surface_site, 0]),
            ankle_x_m=controller.ankles_x(data.qpos),
        )
        if m.fell:
            break
    return CaseRun(name, obstacle, push, log.arrays(), sim)


def reproduce(experiment: Experiment = Experiment()) -> tuple[float, dict[str, CaseRun]]:
    """The wall's position and every case of :data:`CASES`, run."""
    wall_x = wall_position(experiment)
    return wall_x, {name: run_case(name, wall_x, experiment) for name in CASES}


# ---------------------------------------------------------------------------- figures of a run


def stop_time(t_s: np.ndarray, speed_m_s: np.ndarray, threshold_m_s: float) -> float:
    """First time after which ``|speed|`` stays below the threshold to the end; nan if it is not below
    it at the end. A run that is never at or above it rests from its first sample."""
    t_s, speed_m_s = np.asarray(t_s, dtype=float), np.asarray(speed_m_s, dtype=float)
    if t_s.shape != speed_m_s.shape or t_s.size == 0:
        raise ValueError(f"t_s and speed_m_s must be non-empty and of one shape, got {t_s.shape} and {speed_m_s.shape}")
    if not threshold_m_s > 0:
        raise ValueError(f"threshold_m_s must be > 0, got {threshold_m_s!r}")
    moving = np.flatnonzero(np.abs(speed_m_s) >= threshold_m_s)
    if moving.size == 0:
        return float(t_s[0])
    last = int(moving[-1])
    return math.nan if last == t_s.size - 1 else float(t_s[last + 1])


def steps_after(steps: tuple[StepRecord, ...], contact_step_index: int, t_end_s: float) -> tuple[int, int]:
    """(completed steps after the contact step, those of them landing ahead of their stance foot).

    A step that lands within a millimetre of its stance foot is the feet-together stance."""
    done = [s for s in steps if s.index > contact_step_index and s.t_end_s <= t_end_s + 1e-9]
    return len(done), sum(1 for s in done if s.landing_x - s.stance_x > 1e-3)


def stance_ankle_x(log: dict[str, np.ndarray], support: np.ndarray) -> np.ndarray:
    """Measured x of the stance ankle at each row of a case's log: the plan's stance leg, both
    ankles' mean in double support."""
    left, right = log["ankle_x_m"][:, 0], log["ankle_x_m"][:, 1]
    return np.where(support == SIDES[0], left, np.where(support == SIDES[1], right, 0.5 * (left + right)))


def _finite_or_none(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def case_results(run: CaseRun, experiment: Experiment = Experiment()) -> dict:
    """The figures of one case as written to ``results.json`` (see the module docstring)."""
    log, sim = run.log, run.sim
    controller, plan = sim.controller, sim.plan
    status = controller.status
    gait = sim.params["gait"]
    t, com_x, com_v, ankles = log["time_s"], log["com_x_m"], log["com_vx_m_s"], log["ankle_x_m"]
    support = plan.sample(t).support
    stance = stance_ankle_x(log, support)
    contact = controller.stop_plan is not None
    t_end = float(t[-1])
    stop_t = stop_time(t, com_v, experiment.rest_speed_m_s)
    fell, collided = bool(log["fell"].any()), bool(log["collided"].any())
    anchor = status.spring_anchor_x_m if contact else math.nan
    spring = (anchor - float(stance[-1]), controller.stop_plan.k_n_m, sim.biped.robot_mass_kg) if contact else None
    energy = lipm.walking_orbital_energy(float(com_x[-1] - stance[-1]), float(com_v[-1]), gait.cog_height_m, spring)
    if contact:
        step = plan.steps[controller.contact_step_index]
        stride = step.landing_x - step.stance_x
        n_after, n_forward = steps_after(plan.steps, controller.contact_step_index, t_end)
    else:
        stride, n_after, n_forward = math.nan, 0, 0
    margin = float(np.min(log["zmp_margin_m"]))
    obstacle_travel = log["obstacle_x_m"] - log["obstacle_x_m"][0]
    after_contact = t >= controller.contact_time_s  # no row where there was no contact (nan)
    hand_travel = float(np.max(log["hand_front_x_m"][after_contact])) - status.contact_hand_x_m if contact else None
    results = {
        "contact_time_s": _finite_or_none(controller.contact_time_s),
        "modified_stride_m": _finite_or_none(stride),
        "stop_time_s": _finite_or_none(stop_t),
        "final_gap_m": float(log["obstacle_x_m"][-1] - log["front_x_m"][-1]),
        "cog_travel_after_contact_m": float(com_x[-1]) - anchor if contact else None,
        "final_orbital_energy": _finite_or_none(float(energy)),
        "final_push_force_n": float(log["push_force_true_n"][-1]),
        "final_push_force_est_n": float(log["push_force_est_n"][-1]),
        "max_push_force_n": float(np.max(log["push_force_true_n"])),
        "min_zmp_margin_m": _finite_or_none(margin),
        "collided": collided,
        "fell": fell,
        "stopped": bool(math.isfinite(stop_t) and not fell and not collided),
        "steps_after_contact": n_after,
        "forward_steps_after_contact": n_forward,
        "feet_together_at_end": bool(support[-1] == DOUBLE and abs(ankles[-1, 0] - ankles[-1, 1]) < 0.01),
        "final_speed_m_s": float(com_v[-1]),
        "final_time_s": t_end,
        "obstacle_travel_m": float(obstacle_travel[-1]),
        "max_obstacle_travel_m": float(np.max(obstacle_travel)),
        "max_hand_travel_m": hand_travel,
        "k_arm_n_m": controller.stop_plan.k_arm_n_m if contact else None,
        "stop_mode": controller.stop_plan.mode if contact else None,
        "final_mode": log["mode"][-1].value,
        "mode_changes": _mode_changes(log),
        "step_change": controller.step_change,
        "obstacle": dataclasses.asdict(run.obstacle),
        "use_arm_force": run.push.use_arm_force,
    }
    results["acceptance"] = acceptance(run.name, results, run.push)
    return results


def _mode_changes(log: dict[str, np.ndarray]) -> list[dict]:
    modes = log["mode"]
    changes = [0, *np.flatnonzero(modes[1:] != modes[:-1]) + 1]
    return [{"t_s": float(log["time_s"][i]), "mode": modes[i].value} for i in changes]


def acceptance(name: str, results: dict, push: PushParams) -> dict[str, bool]:
    """The issues' acceptance checks of a case's results under the case's push parameters (none
    are set for ``wall_no_arm``).

    The board's are what the paper's robot did at its board, bar the steady push's size (which
    :func:`push_comparison` reports beside the paper's): it rests, without collision or fall,
    the ZMP inside the sole, the board held as a board (the hand never travels past the touch by
    more than ``obstacle_motion_threshold_m``, so the controller never takes it for an obstacle
    that gives way) and the push within f_max."""
    if name == "wall":
        sc = results["step_change"] or {}
        contact, stride, margin = results["contact_time_s"], results["modified_stride_m"], results["min_zmp_margin_m"]
        eq29 = float(lipm.next_step_length(sc["l_rest"], sc["v"], sc["z_b"], sc["k"], sc["m"])) if sc else math.nan
        return {
            "contact_at_4.55_s": contact is not None and abs(contact - PAPER["contact_time_s"]) <= CONTACT_TOLERANCE_S,
            "comes_to_rest": results["stopped"],
            "never_collides_or_falls": not (results["collided"] or results["fell"]),
            "zmp_inside_the_sole": margin is not None and margin > 0.0,
            "stride_near_0.077_m": stride is not None and abs(stride - PAPER["modified_stride_m"]) <= STRIDE_TOLERANCE_M,
            "l_stop_is_eq_29": bool(sc) and math.isclose(sc["l_stop"], eq29, rel_tol=1e-9, abs_tol=1e-12),
        }
    if name == "board":
        margin, travel = results["min_zmp_margin_m"], results["max_hand_travel_m"]
        return {
            "comes_to_rest": results["stopped"],
            "never_collides_or_falls": not (results["collided"] or results["fell"]),
            "zmp_inside_the_sole": margin is not None and margin > 0.0,
            "held_within_the_give_way_threshold": travel is not None and travel <= push.obstacle_motion_threshold_m,
            "push_within_f_max": results["max_push_force_n"] <= push.f_max_n,
        }
    if name == "sliding_box":
        return {
            "walks_3_steps_after_contact": results["forward_steps_after_contact"] >= MIN_STEPS_PUSHING,
            "no_fall": not results["fell"],
            "no_collision": not results["collided"],
            "push_within_f_max": results["max_push_force_n"] <= push.f_max_n,
        }
    return {}


def push_comparison(results: dict[str, dict]) -> dict[str, float | None]:
    """The board's steady push beside the paper's (~5 N, its bending board) and the rigid wall's [N],
    with the board's stiffness [N/m] and deflection at the end [m]; ``board_over_paper`` and
    ``board_over_wall`` are ratios (null where the denominator is 0)."""
    board, wall = results["board"]["final_push_force_n"], results["wall"]["final_push_force_n"]
    paper = PAPER["final_push_force_n"]
    return {
        "paper_n": paper,
        "wall_n": wall,
        "board_n": board,
        "board_over_paper": board / paper,
        "board_over_wall": board / wall if wall else None,
        "board_stiffness_n_m": results["board"]["obstacle"]["stiffness_n_per_m"],
        "board_deflection_m": results["board"]["obstacle_travel_m"],
    }


# ---------------------------------------------------------------------------- outputs


def _number(key: str, fmt: str, scale: float = 1.0):
    """A cell that formats ``results[key]`` (times ``scale``), "-" where it is null."""
    return lambda case: "-" if case[key] is None else fmt.format(scale * case[key])


def _text(key: str):
    return lambda case: str(case[key])


# (quantity, the paper's value for the wall, the cell of one case)
_ROWS = (
    ("contact time [s]", "~4.55", _number("contact_time_s", "{:.3f}")),
    ("modified stride [m]", "0.077", _number("modified_stride_m", "{:.4f}")),
    ("stop time (COG < 0.01 m/s) [s]", "~6", _number("stop_time_s", "{:.2f}")),
    ("final gap, front surface to obstacle [m]", "~0.1 (from where?)", _number("final_gap_m", "{:.3f}")),
    ("COG travel since contact [m]", "", _number("cog_travel_after_contact_m", "{:.3f}")),
    ("final orbital energy E_f [J/kg]", "0.0015", _number("final_orbital_energy", "{:.4f}")),
    ("final push, true [N]", "~5 (board bent)", _number("final_push_force_n", "{:.2f}")),
    ("final push, estimated [N]", "", _number("final_push_force_est_n", "{:.2f}")),
    ("max push, true [N]", "", _number("max_push_force_n", "{:.2f}")),
    ("min ZMP margin in the sole [mm]", "> 0 (inside)", _number("min_zmp_margin_m", "{:.2f}", 1000.0)),
    ("collided", "False", _text("collided")),
    ("fell", "False", _text("fell")),
    ("stopped", "True", _text("stopped")),
    ("steps after contact (forward)", "", lambda case: f"{case['steps_after_contact']} ({case['forward_steps_after_contact']})"),
    ("obstacle travel (board: deflection) [mm]", "", _number("obstacle_travel_m", "{:.1f}", 1000.0)),
    ("max obstacle travel [mm]", "", _number("max_obstacle_travel_m", "{:.1f}", 1000.0)),
    ("max hand travel past the touch [mm]", "", _number("max_hand_travel_m", "{:.1f}", 1000.0)),
    ("k_arm (eq. 20/30) [N/m]", "150 (Fig. 7)", _number("k_arm_n_m", "{:.1f}")),
    ("l_stop (eq. 29) [m]", "", lambda case: f"{case['step_change']['l_stop']:.4f}" if case["step_change"] else "-"),
    ("final mode", "", _text("final_mode")),
)


def markdown_table(results: dict[str, dict]) -> str:
    """The paper's section-5 numbers beside each case's, one row per figure (Markdown)."""
    names = list(results)
    lines = ["| quantity | paper | " + " | ".join(names) + " |", "|---" * (len(names) + 2) + "|"]
    for label, paper, cell in _ROWS:
        lines.append(f"| {label} | {paper} | " + " | ".join(cell(results[name]) for name in names) + " |")
    return "\n".join(lines)


def _acceptance_lines(results: dict[str, dict]) -> list[str]:
    lines = []
    for name, case in results.items():
        checks = case["acceptance"]
        if not checks:
            lines.append(f"- `{name}`: no acceptance criteria (reported as it is).")
            continue
        failed = [check for check, ok in checks.items() if not ok]
        verdict = "all pass" if not failed else "FAILED: " + ", ".join(failed)
        lines.append(f"- `{name}`: {verdict} ({', '.join(checks)}).")
    return lines


def board_paragraph(results: dict[str, dict]) -> str:
    """What the board case shows about the paper's ~5 N (``results.md``), from :func:`push_comparison`."""
    c, board = push_comparison(results), results["board"]
    threshold_m = PushParams().obstacle_motion_threshold_m  # the board case's (case_settings)
    head = (
        f"The paper's aluminium board bent between 5 s and 6 s and its steady push fell to about {c['paper_n']:g} N. "
        f"The simulated board ({c['board_stiffness_n_m']:g} N/m) "
    )
    if not board["acceptance"]["held_within_the_give_way_threshold"]:
        travel = board["max_hand_travel_m"]
        head += (
            f"let the hand travel more than the {1000 * threshold_m:g} mm past the touch that tell the controller an "
            f"obstacle gives way ({'no contact' if travel is None else f'{1000 * travel:.1f} mm at most over the run'}): "
        )
        if board["final_mode"] == Mode.PUSH_THROUGH.value:
            what = "collided with it" if board["collided"] else "walked on"
            return head + f"it pushed through and {what}{' and fell' if board['fell'] else ''}."
        if board["stopped"]:
            return head + (
                "unable to walk on, it finished the stop with the arms as a spring about their pre-contact posture "
                f"and came to rest pushing {c['board_n']:.2f} N (the paper's ~{c['paper_n']:g} N, the wall's {c['wall_n']:.2f} N)."
            )
        return head + "it did not come to rest."
    return head + (
        f"held at a deflection of {1000 * c['board_deflection_m']:.1f} mm with a steady push of {c['board_n']:.2f} N, "
        f"the rigid wall's {c['wall_n']:.2f} N: the arms' push is commanded as a force, eq. 20's k_arm times the "
        "COG's travel since contact, so an obstacle that holds, bent or not, gets the same push; its size depends "
        "on where in the step the hand touches (`--touch-time`)."
    )


def markdown_report(results: dict[str, dict], wall_x_m: float, experiment: Experiment, wall_time_s: float) -> str:
    """``results.md``: the table, the board's push beside the paper's, the acceptance checks and how the run was set up."""
    return "\n".join([
        "# Section 5 of the paper, reproduced in simulation",
        "",
        f"Wall (and board and box) rear face at x = {wall_x_m:.4f} m: where the hand's front is {experiment.touch_time_s} s "
        f"into a free walk. Each case runs {experiment.duration_s} s; the board is a 2 kg plate on a spring of "
        f"{experiment.board_stiffness_n_m:g} N/m; the sliding box is {experiment.box_mass_kg} kg with friction "
        f"{experiment.box_friction}. Definitions: `lipm_push_env/reproduce.py`. Wall time of the {len(results)} cases: "
        f"{wall_time_s:.1f} s.",
        "",
        markdown_table(results),
        "",
        board_paragraph(results),
        "The wall, the sliding box and the wall without arm force show what the controller does beyond the paper's board.",
        "",
        "Acceptance checks:",
        "",
        *_acceptance_lines(results),
        "",
    ])


def _json_ready(value):
    """Non-finite floats as null, numpy scalars as Python numbers, recursively."""
    if isinstance(value, dict):
        return {key: _json_ready(v) for key, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_ready(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value


def _phase_panel(ax, run: CaseRun, frame_x: float, rows: np.ndarray, anchor_x_m: float, title: str, last: str) -> None:
    """COG x relative to ``frame_x`` vs v over ``rows``, on eq. 24's level sets for the contact's k;
    ``last`` names the rows' last point."""
    log, sim = run.log, run.sim
    controller = sim.controller
    x, v = log["com_x_m"][rows] - frame_x, log["com_vx_m_s"][rows]
    k = controller.stop_plan.k_n_m
    z_b, m = sim.params["gait"].cog_height_m, sim.biped.robot_mass_kg
    pad_x, pad_v = 0.02, 0.05
    grid_x, grid_v = np.meshgrid(
        np.linspace(x.min() - pad_x, x.max() + pad_x, 200), np.linspace(min(v.min(), 0.0) - pad_v, v.max() + pad_v, 200)
    )
    spring = (anchor_x_m - frame_x, k, m)
    energy = lipm.walking_orbital_energy(grid_x, grid_v, z_b, spring)
    contours = ax.contour(grid_x, grid_v, energy, levels=15, colors="0.7", linewidths=0.6)
    ax.clabel(contours, fontsize=6, fmt="%.3f")
    ax.contour(grid_x, grid_v, energy, levels=[0.0], colors="k", linewidths=1.0, linestyles="--")
    pushing = log["mode"][rows] != Mode.WALK
    ax.plot(x[~pushing], v[~pushing], ".", ms=2, color="C0", label="walking")
    ax.plot(x[pushing], v[pushing], ".", ms=2, color="C3", label="after contact")
    ax.plot(x[-1], v[-1], "s", color="k", ms=5, label=f"{last}, E_f = {float(lipm.walking_orbital_energy(x[-1], v[-1], z_b, spring)):.4f}")
    ax.set_xlabel("COG x relative to the stance ankle [m]")
    ax.set_ylabel("COG velocity [m/s]")
    ax.set_title(f"{title}\nE_f level sets (eq. 24, k = {k:.0f} N/m, dashed E_f = 0)", fontsize=9)
    ax.legend(fontsize=7)


def figure_phase_plane(run: CaseRun, path: Path) -> Path:
    """Fig. 7: the contact step in its stance frame, and the stopping step in the new one."""
    log, sim = run.log, run.sim
    controller = sim.controller
    step = sim.plan.steps[controller.contact_step_index]
    t = log["time_s"]
    support = sim.plan.sample(t).support
    stance = stance_ankle_x(log, support)
    anchor = controller.status.spring_anchor_x_m
    fig = plotting.figure(11, 4.6)
    in_step = (t >= step.t_start_s) & (t < step.t_end_s)
    frame = float(np.mean(stance[in_step]))
    _phase_panel(fig.add_subplot(1, 2, 1), run, frame, in_step, anchor, f"contact step {step.index} (stance x = {frame:.3f} m)", "step change")
    after = t >= step.t_end_s
    final = float(stance[-1])
    _phase_panel(fig.add_subplot(1, 2, 2), run, final, after, anchor, f"after the step change (final stance x = {final:.3f} m)", "end")
    fig.suptitle(f"Fig. 7: phase plane of the COG, case '{run.name}'", fontsize=10)
    return plotting.save(fig, path, _DPI)


def _per_case_figure(runs: dict[str, CaseRun], draw, title: str, path: Path) -> Path:
    """One panel per case, one above the other; ``draw(ax, run)`` fills one and returns its title."""
    fig = plotting.figure(11, 2.6 * len(runs))
    axes = [fig.add_subplot(len(runs), 1, i + 1) for i in range(len(runs))]
    for ax, run in zip(axes, runs.values()):
        ax.set_title(draw(ax, run), fontsize=9)
        _contact_line(ax, run)
        ax.legend(fontsize=7, loc="upper left")
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(title, fontsize=10)
    return plotting.save(fig, path, _DPI)


def _contact_line(ax, run: CaseRun) -> None:
    contact = run.sim.controller.contact_time_s
    if math.isfinite(contact):
        ax.axvline(contact, color="0.5", ls=":", lw=0.8)


def figure_base_position(runs: dict[str, CaseRun], path: Path) -> Path:
    """Fig. 9: pelvis x over time for every case, the obstacle's rear face dashed."""
    fig = plotting.figure(10, 4.5)
    ax = fig.add_subplot()
    for i, (name, run) in enumerate(runs.items()):
        log = run.log
        ax.plot(log["time_s"], log["base_x_m"], color=f"C{i}", label=f"{name}: base")
        ax.plot(log["time_s"], log["front_x_m"], color=f"C{i}", lw=0.8, alpha=0.6, label=f"{name}: front surface")
        ax.plot(log["time_s"], log["obstacle_x_m"], "--", color=f"C{i}", label=f"{name}: obstacle face")
        _contact_line(ax, run)
    ax.set_ylim(min(float(np.min(r.log["base_x_m"])) for r in runs.values()) - 0.05,
                max(float(np.max(r.log["front_x_m"])) for r in runs.values()) + 0.15)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("x [m]")
    ax.set_title("Fig. 9: base (pelvis) position (dotted: contact)", fontsize=10)
    ax.legend(fontsize=7, ncol=3)
    return plotting.save(fig, path, _DPI)


def _force_panel(ax, run: CaseRun) -> str:
    log = run.log
    ax.plot(log["time_s"], log["push_force_est_n"], label="estimated (observer)")
    ax.plot(log["time_s"], log["push_force_true_n"], "--", label="true (contact)")
    ax.plot(log["time_s"], log["push_force_cmd_n"], ":", color="k", label="commanded")
    if run.obstacle.kind == "board":
        spring = run.obstacle.stiffness_n_per_m * (log["obstacle_x_m"] - log["obstacle_x_m"][0])
        ax.plot(log["time_s"], spring, "-.", color="C2", lw=0.8, label="board's spring (stiffness x deflection)")
    ax.axhline(run.push.f_max_n, color="C3", lw=0.6, label="f_max")
    ax.set_ylabel("push [N]")
    return f"{run.name} ({run.obstacle.stiffness_n_per_m:g} N/m)" if run.obstacle.kind == "board" else run.name


def figure_arm_force(runs: dict[str, CaseRun], path: Path) -> Path:
    """Fig. 10: the arm push, estimated by the observer, true (contact forces) and commanded."""
    return _per_case_figure(runs, _force_panel, "Fig. 10: arm force (both hands)", path)


def figure_hand_position(runs: dict[str, CaseRun], path: Path) -> Path:
    """Fig. 11: the (left) arm tip in the base frame, x and z, every case."""
    fig = plotting.figure(10, 6)
    ax_x, ax_z = fig.add_subplot(2, 1, 1), fig.add_subplot(2, 1, 2)
    for i, (name, run) in enumerate(runs.items()):
        ax_x.plot(run.log["time_s"], run.log["hand_x_base_m"], color=f"C{i}", label=name)
        ax_z.plot(run.log["time_s"], run.log["hand_z_base_m"], color=f"C{i}", label=name)
        _contact_line(ax_x, run)
    ax_x.set_ylabel("x (forward of the hip axis) [m]")
    ax_z.set_ylabel("z (above the hip axis) [m]")
    ax_z.set_xlabel("t [s]")
    ax_x.legend(fontsize=7)
    fig.suptitle("Fig. 11: arm tip in the base frame", fontsize=10)
    return plotting.save(fig, path, _DPI)


def _zmp_panel(ax, run: CaseRun) -> str:
    log = run.log
    ax.fill_between(log["time_s"], log["support_m"][:, 0], log["support_m"][:, 1], color="0.85", label="soles in contact")
    ax.plot(log["time_s"], log["zmp_x_m"], lw=0.8, label="ZMP")
    ax.set_ylabel("x [m]")
    margin = float(np.min(log["zmp_margin_m"]))
    return f"{run.name}: " + (f"smallest margin {1000 * margin:.1f} mm" if math.isfinite(margin) else "at times no foot loaded")


def figure_zmp(runs: dict[str, CaseRun], path: Path) -> Path:
    """Fig. 12: the measured ZMP inside the support interval of the soles in contact."""
    return _per_case_figure(runs, _zmp_panel, "Fig. 12: ZMP and the support interval", path)


def write_figures(runs: dict[str, CaseRun], out: Path) -> list[Path]:
    """The PNGs like the paper's Figs. 7 (the wall case), 9, 10, 11 and 12 (every case)."""
    paths = [
        figure_base_position(runs, out / "fig09_base_position.png"),
        figure_arm_force(runs, out / "fig10_arm_force.png"),
        figure_hand_position(runs, out / "fig11_hand_in_base_frame.png"),
        figure_zmp(runs, out / "fig12_zmp.png"),
    ]
    if "wall" in runs and runs["wall"].sim.controller.stop_plan is not None:
        paths.insert(0, figure_phase_plane(runs["wall"], out / "fig07_phase_plane.png"))
    return paths


def write_outputs(out: Path, experiment: Experiment = Experiment(), figures: bool = True) -> dict[str, dict]:
    """Run :func:`reproduce` and write results.json, results.md, experiment.json and the figures."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"out must be a directory, but {str(out)!r} is a file")
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    wall_x, runs = reproduce(experiment)
    wall_time = time.perf_counter() - start
    results = _json_ready({name: case_results(run, experiment) for name, run in runs.items()})
    results["board"]["push_comparison"] = push_comparison(results)
    (out / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    (out / "results.md").write_text(markdown_report(results, wall_x, experiment, wall_time))
    settings = {"experiment": dataclasses.asdict(experiment), "wall_x_m": wall_x, "simulation_wall_time_s": wall_time, "paper": PAPER}
    (out / "experiment.json").write_text(json.dumps(settings, indent=2) + "\n")
    if figures:
        write_figures(runs, out)
    return results


def add_arguments(parser: argparse.ArgumentParser) -> None:
    defaults = Experiment()
    parser.add_argument("--out", type=Path, default=Path("out/reproduce"), help="output directory (default out/reproduce)")
    parser.add_argument("--duration", type=float, default=defaults.duration_s, help=f"simulated time per case [s] (default {defaults.duration_s})")
    parser.add_argument("--box-mass", type=float, default=defaults.box_mass_kg, help=f"sliding box mass [kg] (default {defaults.box_mass_kg})")
    parser.add_argument("--box-friction", type=float, default=defaults.box_friction, help=f"sliding box friction (default {defaults.box_friction})")
    parser.add_argument(
        "--board-stiffness", type=float, default=defaults.board_stiffness_n_m,
        help=f"the board's spring [N/m] (default {defaults.board_stiffness_n_m:g})",
    )
    parser.add_argument(
        "--touch-time", type=float, default=defaults.touch_time_s,
        help=f"time into the free walk at which the hand reaches the obstacle [s] (default {defaults.touch_time_s}, the paper's contact)",
    )
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")


GATING_CASES = ("wall", "board")
"""The cases whose acceptance checks set :func:`run`'s exit status (the paper's experiment)."""


def run(args: argparse.Namespace) -> int:
    """Write the outputs, print the table; exit status 1 when a check of a :data:`GATING_CASES` case fails."""
    experiment = Experiment(
        duration_s=args.duration, box_mass_kg=args.box_mass, box_friction=args.box_friction,
        board_stiffness_n_m=args.board_stiffness, touch_time_s=args.touch_time,
    )
    start = time.perf_counter()
    results = write_outputs(args.out, experiment, figures=not args.no_figures)
    print(markdown_table(results))
    print(board_paragraph(results))
    print("\n".join(_acceptance_lines(results)))
    print(f"wrote {args.out}/results.json, results.md, experiment.json{'' if args.no_figures else ' and figures'} "
          f"in {time.perf_counter() - start:.1f} s")
    return 0 if all(all(results[name]["acceptance"].values()) for name in GATING_CASES) else 1
