"""The section-5 consistency check, recomputed by numerical integration, and its CLI."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from lipm_push_env import cli

from lipm_push_env.core import lipm

from lipm_push_env.experiments import paper_check
from lipm_push_env.experiments.paper_check import PaperCase

G = 9.81


def integrate(acceleration, x0, v0, duration):
    sol = solve_ivp(lambda _t, y: [y[1], acceleration(y[0])], (0.0, duration), [x0, v0], rtol=1e-12, atol=1e-14)
    return sol.y[:, -1]


def stride_by_integration(case: PaperCase) -> float:
    """The modified stride from the ODEs (eqs. 10, 19, 21) and eq. 29's quadratic via np.roots."""
    z_b, m, half = case.cog_height_m, case.mass_kg, 0.5 * case.stride_m
    v_start = lipm.orbit_velocity(case.stride_m, case.step_period_s, z_b)
    x_c, v_c = integrate(lambda x: G / z_b * x, -half, v_start, case.contact_time_s)
    k = case.tip_height_ratio * case.f_max_n / case.touch_ahead_m
    t_rest = case.step_period_s - case.contact_time_s
    x_rest, v_rest = integrate(lambda x: G / z_b * x - k / m * (x - x_c), x_c, v_c, t_rest)
    roots = np.roots([G / z_b + k / m, 2 * k / m * (x_rest - x_c), -v_rest**2])
    return x_rest + roots[roots > 0].item()


@pytest.mark.parametrize("cog_height_m", np.linspace(0.5, 0.6, 6))
def test_modified_stride_matches_the_notes_range(cog_height_m):
    result = paper_check.paper_consistency(cog_height_m=cog_height_m)
    assert 0.0745 <= round(result.modified_stride_m, 4) <= 0.0764
    assert result.k_n_per_m == pytest.approx(150.0)
    assert result.modified_stride_m == pytest.approx(stride_by_integration(result.case), rel=1e-9)


@pytest.mark.parametrize("tip_height_ratio", [0.9, 1.5])
def test_modified_stride_matches_integration_for_other_tip_heights(tip_height_ratio):
    case = PaperCase(tip_height_ratio=tip_height_ratio)
    result = paper_check.paper_consistency(case)
    assert result.k_n_per_m == pytest.approx(150.0 * tip_height_ratio)
    assert result.modified_stride_m == pytest.approx(stride_by_integration(case), rel=1e-9)


def test_contact_comes_just_past_the_ankle_so_a_step_is_needed():
    result = paper_check.paper_consistency()
    assert result.x_contact_m > 0  # 0.55 s into a symmetric 1 s step
    assert result.w_f2_per_s2 > 0
    assert not result.can_stop_without_step
    assert result.l_rest_m + result.x_contact_m == pytest.approx(result.x_rest_m)


def test_tip_height_ratio_for_the_papers_stride():
    case = PaperCase(cog_height_m=0.5)
    ratio = paper_check.tip_height_ratio_for_stride(paper_check.PAPER_STRIDE_M, case)
    assert 0.85 < ratio < 1.0
    stride = paper_check.paper_consistency(case, tip_height_ratio=ratio).modified_stride_m
    assert stride == pytest.approx(paper_check.PAPER_STRIDE_M, abs=1e-8)


@pytest.mark.parametrize(
    "changes, message",
    [
        (dict(contact_time_s=1.0), "PaperCase.contact_time_s must be < step_period_s"),
        (dict(cog_height_m=0.0), "PaperCase.cog_height_m must be > 0"),
        (dict(tip_height_ratio=30.0), "pushes the COG back behind its contact point"),
    ],
)
def test_invalid_cases_raise(changes, message):
    with pytest.raises(ValueError, match=message):
        paper_check.paper_consistency(**changes)


def test_cli_prints_the_table(capsys):
    assert cli.main(["paper-check", "--cog-height", "0.5", "0.6"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split()[:2] == ["z_b", "[m]"]
    rows = {line.split()[0]: line.split() for line in lines[1:3]}
    assert set(rows) == {"0.500", "0.600"}
    assert rows["0.500"][-2:] == ["0.0764", "0.077"]
    assert rows["0.600"][-2:] == ["0.0745", "0.077"]


def test_cli_reports_bad_options(capsys):
    assert cli.main(["paper-check", "--contact-time-s", "2.0"]) == 2
    assert "contact_time_s must be < step_period_s" in capsys.readouterr().err


def test_module_entry_point_runs():
    done = subprocess.run(
        [sys.executable, "-m", "lipm_push_env.cli", "paper-check"],
        cwd=Path(__file__).resolve().parents[1],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 0, done.stderr
    assert "0.0754" in done.stdout and "0.077" in done.stdout
