"""scripts/loop_profile.py: the line sampler, its report, and a short sampled run."""

from __future__ import annotations

import signal

import pytest

from repo_scripts import load_script

pytestmark = pytest.mark.skipif(not hasattr(signal, "setitimer"), reason="sampling needs signal.setitimer (Unix)")


@pytest.fixture(scope="module")
def script():
    return load_script("scripts/loop_profile.py")


def _busy(n: int) -> float:
    total = 0.0
    for i in range(n):
        total += i * 0.5
    return total


def test_the_sampler_counts_only_while_enabled_and_puts_the_handler_back(script):
    before = signal.getsignal(signal.SIGALRM)
    with script.LineSampler(0.0002) as sampler:
        _busy(300_000)  # not enabled: not counted
        assert sampler.samples == 0
        sampler.enable()
        _busy(300_000)
        sampler.disable()
        counted = sampler.samples
        _busy(300_000)
    assert counted > 0 and sampler.samples == counted
    assert signal.getsignal(signal.SIGALRM) is before
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)
    report = script.report(sampler, top=5)
    assert report.splitlines()[0] == f"{counted} samples while enabled (around each env step); lines (self):"
    assert "_busy" in report  # the function that ran while enabled


def test_bad_settings_are_errors(script):
    with pytest.raises(ValueError, match="interval_s"):
        script.LineSampler(0.0)
    with pytest.raises(RuntimeError, match="no samples"):
        script.report(script.LineSampler(0.001))
    with pytest.raises(SystemExit):
        script.main(["--passes", "0"])


def test_a_sampled_episode_puts_most_of_env_step_in_the_physics_lines(script):
    sampler = script.sample_episodes("LipmPush-v0", episodes=1, passes=1, interval_s=0.0003)
    report = script.report(sampler, top=10)
    lines = report.splitlines()
    shares = [float(line.split("%")[0]) for line in lines[1 : lines.index("functions (callees included):")]]
    assert shares == sorted(shares, reverse=True) and sum(shares) <= 100.0 + 0.05 * len(shares)
    # The samples lie inside env.step (but for the timing lines around it), and an mj_step line of
    # the control period leads.
    steps = [n for code, n in sampler.functions.items() if code.co_filename.endswith("env.py") and code.co_name == "step"]
    assert len(steps) == 1 and steps[0] >= 0.97 * sampler.samples
    assert "lipm_push_env/sim/simulation.py" in lines[1] and ("_run_period" in lines[1] or "_step_without_sensors" in lines[1])
