"""The section-5 reproduction: the four cases, their figures against independent computation, outputs."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lipm_push_env import cli

from lipm_push_env.core import lipm

from lipm_push_env.experiments import reproduce
from lipm_push_env.control.controller import Mode
from lipm_push_env.control.gait import StepRecord
from lipm_push_env.robot.names import SIDES

ROOT = Path(__file__).resolve().parents[1]
CASE_KEYS = {
    "contact_time_s", "modified_stride_m", "stop_time_s", "final_gap_m", "final_orbital_energy",
    "final_push_force_n", "max_push_force_n", "min_zmp_margin_m", "collided", "fell", "stopped",
    "steps_after_contact", "step_change",
}
STEP_CHANGE_KEYS = {"x", "v", "l_rest", "k", "z_b", "m", "l_stop"}


@pytest.fixture(scope="module")
def script_out(tmp_path_factory) -> tuple[int, Path]:
    """The thin script run end to end (figures included), as a user runs it."""
    out = tmp_path_factory.mktemp("reproduce")
    done = subprocess.run(
        [sys.executable, str(ROOT / "eval" / "reproduce_paper.py"), "--out", str(out)],
        cwd=ROOT, capture_output=True, text=True, timeout=120,
        env={**os.environ, "PYTHONPATH": str(ROOT)},  # this tree's package, not an installed one
    )
    assert done.returncode in (0, 1), done.stderr
    return done.returncode, out


@pytest.fixture(scope="module")
def results(script_out) -> dict:
    return json.loads((script_out[1] / "results.json").read_text())


@pytest.fixture(scope="module")
def runs() -> tuple[float, dict[str, reproduce.CaseRun]]:
    return reproduce.reproduce()


def test_results_json_has_every_case_and_key(results):
    assert list(results) == list(reproduce.CASES)
    for name, case in results.items():
        assert CASE_KEYS <= set(case), name
        assert STEP_CHANGE_KEYS <= set(case["step_change"]), name
        assert isinstance(case["collided"], bool) and isinstance(case["fell"], bool) and isinstance(case["stopped"], bool)


def test_wall_meets_the_acceptance_figures(script_out, results):
    wall = results["wall"]
    assert wall["contact_time_s"] == pytest.approx(4.55, abs=0.1)
    assert wall["stopped"] and abs(wall["final_speed_m_s"]) < 0.01
    assert not wall["collided"] and not wall["fell"]
    assert wall["min_zmp_margin_m"] > 0.0
    assert wall["modified_stride_m"] == pytest.approx(0.077, abs=0.01)
    sc = wall["step_change"]
    assert sc["l_stop"] == pytest.approx(float(lipm.next_step_length(sc["l_rest"], sc["v"], sc["z_b"], sc["k"], sc["m"])), rel=1e-12)
    assert all(wall["acceptance"].values()) and script_out[0] == 0
    # Eq. 20 with the hand 0.1 m ahead of the front surface: k_arm near f_max / 0.1 m = 150 N/m.
    assert wall["k_arm_n_m"] == pytest.approx(150.0, rel=0.05)


def test_wall_stride_is_where_the_swing_foot_landed(runs):
    _, cases = runs
    run = cases["wall"]
    c, log = run.sim.controller, run.log
    step = run.sim.plan.steps[c.contact_step_index]
    after = np.searchsorted(log["time_s"], step.t_end_s + 0.1)
    swing = SIDES.index(step.swing)
    landed = log["ankle_x_m"][after, swing] - log["ankle_x_m"][after, 1 - swing]
    assert landed == pytest.approx(step.landing_x - step.stance_x, abs=0.005)


def test_wall_figures_by_independent_computation(runs, results):
    wall_x, cases = runs
    run, wall = cases["wall"], results["wall"]
    log, sim = run.log, run.sim
    c = sim.controller
    # The wall does not move: the gap is its x minus the upright body's front (pelvis + offset).
    assert log["obstacle_x_m"][-1] == pytest.approx(wall_x, abs=1e-4)
    assert wall["final_gap_m"] == pytest.approx(wall_x - (log["base_x_m"][-1] + sim.biped.front_surface_x_m), abs=0.005)
    # Eq. 24 written out, at the final state, feet together: stance = mean of both ankles.
    stance = float(np.mean(log["ankle_x_m"][-1]))
    x, v = log["com_x_m"][-1] - stance, log["com_vx_m_s"][-1]
    x_a = c.status.spring_anchor_x_m - stance
    k, m, z_b = c.stop_plan.k_n_m, sim.biped.robot_mass_kg, sim.params["gait"].cog_height_m
    by_hand = 0.5 * v**2 - 0.5 * (9.81 / z_b - k / m) * x**2 - k * x_a * x / m
    assert wall["final_orbital_energy"] == pytest.approx(by_hand, rel=1e-9, abs=1e-12)
    # At rest the arms push as the eq. 20 spring at the COG's travel since contact.
    travel = log["com_x_m"][-1] - c.status.spring_anchor_x_m
    assert wall["cog_travel_after_contact_m"] == pytest.approx(travel)
    assert wall["final_push_force_n"] == pytest.approx(c.stop_plan.k_arm_n_m * travel, rel=0.05)
    assert wall["stop_time_s"] == pytest.approx(reproduce.stop_time(log["time_s"], log["com_vx_m_s"], 0.01))
    assert wall["stop_time_s"] < log["time_s"][-1] and np.all(np.abs(log["com_vx_m_s"][log["time_s"] >= wall["stop_time_s"]]) < 0.01)


@pytest.mark.parametrize("name", ["board", "sliding_box", "wall_no_arm"])
def test_other_cases_report_what_the_log_shows(runs, results, name):
    _, cases = runs
    run, case = cases[name], results[name]
    log = run.log
    assert case["collided"] == bool(log["collided"].any())
    assert case["fell"] == bool(log["fell"].any())
    assert case["final_mode"] == run.sim.controller.mode.value == log["mode"][-1].value
    assert case["mode_changes"][0]["mode"] == Mode.WALK.value
    assert [c["mode"] for c in case["mode_changes"]][-1] == log["mode"][-1].value
    assert case["stopped"] == (abs(log["com_vx_m_s"][-1]) < 0.01 and not case["fell"] and not case["collided"])
    assert case["max_push_force_n"] == pytest.approx(float(np.max(log["push_force_true_n"])))
    assert case["obstacle_travel_m"] == pytest.approx(log["obstacle_x_m"][-1] - log["obstacle_x_m"][0])
    assert case["max_obstacle_travel_m"] == pytest.approx(np.max(log["obstacle_x_m"]) - log["obstacle_x_m"][0])
    assert case["acceptance"] == reproduce.acceptance(name, case, run.push)


def test_board_holds_its_push_as_its_spring_and_gets_the_walls(runs, results):
    _, cases = runs
    run, board, wall = cases["board"], results["board"], results["wall"]
    log, c = run.log, run.sim.controller
    k = reproduce.Experiment().board_stiffness_n_m
    assert run.obstacle.kind == "board" and run.obstacle.stiffness_n_per_m == k
    assert board["obstacle"]["mass_kg"] == 2.0 and board["obstacle"]["damping_n_s_per_m"] == pytest.approx(0.4 * math.sqrt(2.0 * k))
    assert board["stopped"] and all(board["acceptance"].values())
    # At rest the board's spring carries the whole push: stiffness times deflection.
    deflection = log["obstacle_x_m"][-1] - log["obstacle_x_m"][0]
    assert 0.0 < deflection < run.push.obstacle_motion_threshold_m
    assert board["final_push_force_n"] == pytest.approx(k * deflection, rel=0.02)
    # The hands stay on the board: their travel past the touch is the board's since then.
    touched = np.searchsorted(log["time_s"], c.contact_time_s)
    board_since_touch = np.max(log["obstacle_x_m"][touched:]) - log["obstacle_x_m"][touched]
    assert board["max_hand_travel_m"] == pytest.approx(board_since_touch, abs=5e-4)
    assert board["max_hand_travel_m"] < run.push.obstacle_motion_threshold_m
    # The arms push a commanded force (eq. 20 from the COG's travel): the board gets the wall's push.
    assert board["final_push_force_n"] == pytest.approx(wall["final_push_force_n"], abs=0.2)
    assert board["final_push_force_n"] == pytest.approx(c.stop_plan.k_arm_n_m * board["cog_travel_after_contact_m"], rel=0.05)


def test_push_comparison_sets_the_board_beside_the_paper_and_the_wall(results):
    comparison = results["board"]["push_comparison"]
    board, wall = results["board"]["final_push_force_n"], results["wall"]["final_push_force_n"]
    assert comparison == pytest.approx({
        "paper_n": 5.0, "wall_n": wall, "board_n": board, "board_over_paper": board / 5.0, "board_over_wall": board / wall,
        "board_stiffness_n_m": 3000.0, "board_deflection_m": results["board"]["obstacle_travel_m"],
    })
    assert f"steady push of {board:.2f} N, the rigid wall's {wall:.2f} N" in reproduce.board_paragraph(results)


def test_a_soft_board_is_taken_for_a_box_fails_its_checks_and_the_exit_status(tmp_path, capsys):
    # 1000 N/m (the scenarios' default board): the hand travels past the give-way threshold first.
    parser = cli.argparse.ArgumentParser()
    reproduce.add_arguments(parser)
    assert reproduce.run(parser.parse_args(["--out", str(tmp_path), "--no-figures", "--board-stiffness", "1000"])) == 1
    results = json.loads((tmp_path / "results.json").read_text())
    board = results["board"]
    assert board["max_hand_travel_m"] > 0.005 and board["final_mode"] == Mode.PUSH_THROUGH.value
    assert not board["acceptance"]["held_within_the_give_way_threshold"] and not board["acceptance"]["comes_to_rest"]
    assert all(results["wall"]["acceptance"].values())
    text = reproduce.board_paragraph(results)
    assert "The simulated board (1000 N/m) let the hand travel more than the 5 mm" in text
    assert text in capsys.readouterr().out and text in (tmp_path / "results.md").read_text()


def test_without_arm_force_no_push_is_commanded(runs, results):
    _, cases = runs
    assert np.all(cases["wall_no_arm"].log["push_force_cmd_n"] == 0.0)
    assert results["wall_no_arm"]["step_change"]["k"] == 0.0


def test_stop_time():
    t = np.arange(6) * 0.1
    assert reproduce.stop_time(t, [0.5, 0.02, 0.005, 0.02, 0.001, 0.0], 0.01) == pytest.approx(0.4)
    assert math.isnan(reproduce.stop_time(t, [0.0, 0.0, 0.0, 0.0, 0.0, -0.2], 0.01))
    assert reproduce.stop_time(t, np.zeros(6), 0.01) == 0.0
    with pytest.raises(ValueError, match="threshold_m_s"):
        reproduce.stop_time(t, np.zeros(6), 0.0)
    with pytest.raises(ValueError, match="one shape"):
        reproduce.stop_time(t, np.zeros(5), 0.01)


def test_steps_after_contact_counts_completed_and_forward_steps():
    def step(i, t0, stance, landing):
        return StepRecord(i, "walk", t0, 1.0, "left", stance, "right", stance - 0.1, landing)

    steps = (step(0, 2.0, 0.0, 0.1), step(1, 3.0, 0.1, 0.17), step(2, 4.0, 0.17, 0.27), step(3, 5.0, 0.27, 0.27), step(4, 6.0, 0.27, 0.37))
    assert reproduce.steps_after(steps, 1, 6.5) == (2, 1)
    assert reproduce.steps_after(steps, 1, 7.0) == (3, 2)
    assert reproduce.steps_after(steps, 4, 9.0) == (0, 0)


def test_markdown_and_figures(script_out, results):
    out = script_out[1]
    table = reproduce.markdown_table(results)
    assert table.splitlines()[0] == "| quantity | paper | wall | board | sliding_box | wall_no_arm |"
    assert "| modified stride [m] | 0.077 | " + f"{results['wall']['modified_stride_m']:.4f}" in table
    assert table in (out / "results.md").read_text()
    for name in ("fig07_phase_plane", "fig09_base_position", "fig10_arm_force", "fig11_hand_in_base_frame", "fig12_zmp"):
        assert (out / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    settings = json.loads((out / "experiment.json").read_text())
    assert settings["experiment"]["duration_s"] == reproduce.Experiment().duration_s


def test_bad_settings_raise_naming_the_problem(tmp_path):
    with pytest.raises(ValueError, match="touch_time_s"):
        reproduce.Experiment(touch_time_s=12.0)
    with pytest.raises(ValueError, match="n_steps"):
        reproduce.Experiment(n_steps=2.5)
    with pytest.raises(ValueError, match="box_friction"):
        reproduce.Experiment(box_friction=0.0)
    with pytest.raises(ValueError, match="board_stiffness_n_m"):
        reproduce.Experiment(board_stiffness_n_m=0.0)
    with pytest.raises(ValueError, match="case must be one of"):
        reproduce.case_settings("door", 0.5, reproduce.Experiment())
    file = tmp_path / "a_file"
    file.write_text("")
    with pytest.raises(ValueError, match="must be a directory"):
        reproduce.write_outputs(file)


def test_cli_entry_parses_the_options():
    assert cli.SUBCOMMANDS["reproduce"][0] == "lipm_push_env.experiments.reproduce"
    parser = cli.argparse.ArgumentParser()
    reproduce.add_arguments(parser)
    args = parser.parse_args(["--out", "x", "--box-mass", "1.4", "--no-figures"])
    assert args.out == Path("x") and args.box_mass == 1.4 and args.no_figures
    assert args.board_stiffness == reproduce.Experiment().board_stiffness_n_m and args.touch_time == reproduce.Experiment().touch_time_s
    args = parser.parse_args(["--board-stiffness", "1000", "--touch-time", "4.2"])
    assert args.board_stiffness == 1000.0 and args.touch_time == 4.2
