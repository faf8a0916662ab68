"""scripts/instruction_count.py: the parsing of callgrind's totals, the workload, and its errors.

The script's real runs (under valgrind, ~1 min an episode) are not part of the suite."""

from __future__ import annotations

import pytest

from repo_scripts import load_script

ANNOTATED = """\
--------------------------------------------------------------------------------
Ir
--------------------------------------------------------------------------------
2,467,079,448 (100.0%)  PROGRAM TOTALS

--------------------------------------------------------------------------------
Ir                    file:function
--------------------------------------------------------------------------------
2,000,000,000 (81.07%)  ???:main [/usr/bin/python3.11]
  732,486,238 (29.69%)  ???:mj_step [/x/site-packages/mujoco/libmujoco.so.4.1.0]
  300,000,000 (12.16%)  ???:mj_step1 [/x/site-packages/mujoco/libmujoco.so.4.1.0]
"""


@pytest.fixture(scope="module")
def script():
    return load_script("scripts/instruction_count.py")


def test_the_totals_and_mj_step_are_read_from_the_annotation(script):
    # mj_step1 is another function: only the line of mj_step itself counts.
    assert script._count(ANNOTATED) == (2_467_079_448, 732_486_238)


def test_an_annotation_without_totals_is_an_error(script):
    with pytest.raises(RuntimeError, match="PROGRAM TOTALS"):
        script._count("nothing here\n")


def test_the_workload_steps_the_episodes_or_only_resets_them(script):
    assert script.workload("LipmPush-v1", 1, resets_only=True) == 0
    assert script.workload("LipmPush-v1", 1, resets_only=False) > 10


def test_without_valgrind_it_says_what_it_needs(script, monkeypatch, capsys):
    monkeypatch.setattr(script.shutil, "which", lambda tool: None)
    assert script.main(["--episodes", "1"]) == 2
    assert "valgrind" in capsys.readouterr().err


def test_a_bad_episode_count_is_refused_by_name(script, capsys):
    with pytest.raises(SystemExit):
        script.main(["--episodes", "0"])
    assert "--episodes" in capsys.readouterr().err


def test_the_bytecode_count_names_the_modules_of_the_control_loop(script):
    report = script.bytecodes("LipmPush-v1", 1, top=40)
    first, *rest = report.splitlines()
    assert "bytecodes per env step" in first and int(first.split(": ")[1].split()[0].replace(",", "")) > 1000
    listed = "\n".join(rest)
    for module in ("controller.py", "kinematics.py", "gait.py", "observer.py", "simulation.py", "env.py"):
        assert module in listed
    shares = [float(line.split("%")[0]) for line in rest[: rest.index("  by function (bytecodes per env step, calls per env step):")]]
    # Each share is rounded to 0.1%: their sum is 100% to within 0.05% per module listed.
    rounding = 0.05 * len(shares) + 1e-9
    assert shares == sorted(shares, reverse=True) and 99.0 - rounding <= sum(shares) <= 100.0 + rounding
