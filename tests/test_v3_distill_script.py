"""scripts/v3_distill.py end to end on smoke settings: a quick teacher, one DAgger round, both
played on the first scenarios of the study's evaluation set under their own names."""

from __future__ import annotations

import json

import pytest
from repo_scripts import load_script

from lipm_push_env.experiments.evaluation import episode_records
from lipm_push_env.experiments.episodes import add_arguments


def test_teacher_student_and_evaluation(tmp_path, capsys):
    script = load_script("scripts/v3_distill.py")
    teacher, student, evaluation = tmp_path / "teacher", tmp_path / "student", tmp_path / "evaluation"
    assert script.main(["teacher", "--out", str(teacher), "--quick"]) == 0
    assert script.main(["student", "--teacher", str(teacher), "--out", str(student), "--iterations", "1", "--episodes", "2"]) == 0
    record = json.loads((student / "run.json").read_text(encoding="utf-8"))
    assert record["distilled_from"] == str(teacher) and [r["beta"] for r in record["rounds"]] == [1.0]
    assert script.main(["evaluate", "--teacher", str(teacher), "--student", str(student), "--out", str(evaluation), "--episodes", "8"]) == 0
    out = capsys.readouterr().out
    assert "teacher: success" in out and "over 8 scenarios" in out
    stored = episode_records(evaluation)
    assert set(stored) == {"teacher", "student"} and all(len(v) == 8 for v in stored.values())
    # scripts/v3_decisions.py plays the teacher beside trained models: one row per (kind, demand, policy).
    decisions = load_script("scripts/v3_decisions.py")
    assert decisions.main(["--episodes", "8", "--teacher", f"t={teacher}", f"s={student}"]) == 0
    rows = [line.split(" | ") for line in capsys.readouterr().out.splitlines()[2:]]
    assert {r[2] for r in rows} == {"analytic", "identify_excite", "t", "s"}
    assert sum(int(r[3]) for r in rows if r[2] == "t") == 8
    with pytest.raises(ValueError, match="with the privileged entries gives"):
        decisions.main(["--episodes", "8", "--teacher", f"t={student}"])


def test_the_eval_command_does_not_offer_the_policies_only_model_dirs_give():
    import argparse

    parser = argparse.ArgumentParser()
    add_arguments(parser)
    for name in ("teacher", "student", "direct"):
        with pytest.raises(SystemExit):
            parser.parse_args(["--policies", name])
    assert parser.parse_args(["--policies", "residual", "privileged"]).policies == ["residual", "privileged"]


def test_the_committed_distillation_gives_the_page_s_table():
    """docs/v3.md's teacher-and-student table, recomputed from results/v3-distill's and results/v3-study's committed episodes."""
    from repo_scripts import ROOT

    script = load_script("scripts/v3_distill.py")
    table = script.comparison(ROOT / "results" / "v3-distill", ROOT / "results" / "v3-study")
    page = (ROOT / "docs" / "v3.md").read_text(encoding="utf-8")
    section = page[page.index("### A privileged teacher and its distilled student"):page.index("## What is left")]
    rows = table.splitlines()
    assert len(rows) == 2 + 1 + 2 * 2 + 3  # header, the base, two seeds' teacher and student, three references
    for line in rows:
        assert line in section, line


def test_a_root_without_evaluations_is_named(tmp_path):
    script = load_script("scripts/v3_distill.py")
    with pytest.raises(SystemExit, match="has an evaluation"):
        script.comparison(tmp_path, tmp_path)


def test_the_contact_exploration_pilot_s_figures_are_the_committed_episodes():
    """docs/v3.md's bullet on the contact-exploration pilot: its success and its paired count against the residual's seed 0."""
    from repo_scripts import ROOT

    from lipm_push_env.experiments.stats import sign_test_p

    def outcomes(path):
        (episodes,) = episode_records(ROOT / path).values()
        return {sid: r["is_success"] for sid, r in episodes.items()}

    pilot, residual = outcomes("results/v3-contact-explore/runs/residual-s0/final"), outcomes("results/v3-study/residual/runs/residual-s0/final")
    assert pilot.keys() == residual.keys() and len(pilot) == 400
    wins = sum(pilot[s] and not residual[s] for s in pilot)
    losses = sum(residual[s] and not pilot[s] for s in pilot)
    page = " ".join((ROOT / "docs" / "v3.md").read_text(encoding="utf-8").split())
    claim = (f"ends at {100 * sum(pilot.values()) / 400:.1f}% against the same seed's {100 * sum(residual.values()) / 400:.1f}% "
             f"({wins} wins, {losses} losses, p = {sign_test_p(wins, losses):.2f})")
    assert claim in page, claim
