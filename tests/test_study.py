"""The study: its grid, its statistics, and a tiny real study that resumes."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from lipm_push_env import cli
from lipm_push_env.experiments.study import RunSpec, StudyConfig, hyperparameter_grid, run_specs
from lipm_push_env.experiments.study_stats import interval_over_seeds, median_seed, score_matrices


def test_the_grid_is_methods_by_points_by_seeds_with_names_that_say_so():
    config = StudyConfig(seeds=(0, 1), hyperparameters=hyperparameter_grid(["learning_rate=3e-4,1e-4"]))
    specs = run_specs(config)
    assert len(specs) == 2 * 2 * 2
    assert specs[0] == RunSpec("residual", 0, 0) and specs[0].name(config) == "residual-h0-s0"
    assert RunSpec("direct", 2, 0).name(StudyConfig()) == "direct-s2"
    assert config.hyperparameters == ((("learning_rate", 3e-4),), (("learning_rate", 1e-4),))
    assert hyperparameter_grid([]) == ((),)
    assert hyperparameter_grid(["n_steps=64,128", "gamma=0.9"])[1] == (("n_steps", 128), ("gamma", 0.9))


@pytest.mark.parametrize(
    "changes, message",
    [({"methods": ("ppo",)}, "methods must be some of"), ({"seeds": (0, 0)}, "seeds must be distinct"),
     ({"seeds": (-1,)}, "non-negative"), ({"timesteps": 0}, "timesteps must be >= 1"), ({"env_id": "CartPole-v1"}, "env_id")],
)
def test_bad_settings_raise_naming_them(changes, message):
    with pytest.raises(ValueError, match=message):
        StudyConfig(**changes)


def test_a_config_file_trains_every_run_with_its_entry_and_is_recorded_only_when_given(tmp_path):
    from lipm_push_env.experiments.study import _train_config

    assert "config_file" not in StudyConfig().as_json()  # studies recorded before the field resume as they were
    path = tmp_path / "ppo.yaml"
    path.write_text(
        "LipmPush-v1:\n  n_steps: 64\n  batch_size: 32\n  use_sde: true\n  sde_sample_freq: 8\n"
        "  env_kwargs: {stall_penalty: 10.0}\n"
    )
    config = StudyConfig(config_file=str(path), env_kwargs=(("timeout_penalty", 2.0),))
    assert config.as_json()["config_file"] == str(path)
    train = _train_config(config, RunSpec("direct", 0, 0))
    assert (train.n_steps, train.use_sde, train.sde_sample_freq) == (64, True, 8)
    assert train.env_kwargs == {"stall_penalty": 10.0, "timeout_penalty": 2.0, "action_mode": "direct"}
    assert _train_config(StudyConfig(), RunSpec("residual", 0, 0)).n_steps == 1024  # the package's entry
    with pytest.raises(ValueError, match="config_file 'nowhere.yaml' is not a file"):
        StudyConfig(config_file="nowhere.yaml")


def test_a_set_too_small_for_the_obstacle_kinds_fails_before_any_training(tmp_path):
    with pytest.raises(SystemExit, match="n must be an integer >= 4"):
        cli.main(["study", "--out-dir", str(tmp_path / "s"), "--validation-episodes", "2"])
    assert not (tmp_path / "s").exists()


def test_bad_sweep_options_are_rejected():
    with pytest.raises(ValueError, match="--hp takes NAME=V1,V2"):
        hyperparameter_grid(["learning_rate"])


def test_the_interval_over_seeds_is_students_t():
    mean, low, high = interval_over_seeds([0.6, 0.7, 0.8])
    # t(0.975, 2) = 4.3027; s = 0.1; half = 4.3027 * 0.1 / sqrt(3)
    assert mean == pytest.approx(0.7) and high - mean == pytest.approx(4.302653 * 0.1 / math.sqrt(3), rel=1e-5)
    assert mean - low == pytest.approx(high - mean)
    assert interval_over_seeds([0.5]) == (0.5, 0.0, 1.0)  # one seed: no spread to estimate


def test_the_interval_over_seeds_stays_inside_the_rates_range():
    # two seeds at 0.95 and 0.55: t(0.975, 1) = 12.706, half = 12.706 * 0.2828 / sqrt(2) = 2.54, far past both ends.
    assert interval_over_seeds([0.95, 0.55]) == (pytest.approx(0.75), 0.0, 1.0)
    mean, low, high = interval_over_seeds([0.98, 0.99, 1.0])
    assert high == 1.0 and low == pytest.approx(0.99 - 4.302653 * 0.01 / math.sqrt(3), rel=1e-5)


def _run(method: str, seed: int, validation: float, kinds=(0.5, 0.6)) -> dict:
    return {
        "method": method, "seed": seed, "curve": [{"steps": 10, "success": 0.0}, {"steps": 20, "success": validation}],
        "final": {"success": float(np.mean(kinds)), "success_by_kind": dict(zip(("wall", "board"), kinds))},
    }


def test_the_shipped_seed_is_the_median_by_validation_not_the_best():
    runs = [_run("residual", 0, 0.9), _run("residual", 1, 0.5), _run("residual", 2, 0.7), _run("direct", 3, 0.99)]
    assert median_seed(runs)["seed"] == 2
    assert median_seed(runs[:2])["seed"] == 1  # the lower middle of an even count
    with pytest.raises(ValueError, match="no run of direct"):
        median_seed(runs[:3], "direct")


def test_score_matrices_have_a_row_per_seed_and_a_column_per_kind():
    runs = [_run("residual", 0, 0.9, (0.9, 0.8)), _run("residual", 1, 0.5, (0.7, 0.6))]
    matrices = score_matrices(runs, {"analytic": {"success_by_kind": {"wall": 1.0, "board": 0.5}}})
    assert matrices["residual"].tolist() == [[0.9, 0.8], [0.7, 0.6]]
    assert matrices["analytic"].tolist() == [[1.0, 0.5]]


def test_a_tiny_study_writes_the_layout_and_resumes_without_redoing_runs(tmp_path):
    pytest.importorskip("rliable", reason="the study's statistics need rliable (pip install '.[study]')")
    (tmp_path / "constant.json").write_text(json.dumps({"action": [0.0, 0.25]}))
    out = tmp_path / "study"
    argv = [
        "study", "--out-dir", str(out), "--seeds", "0", "--timesteps", "128", "--checkpoint-freq", "64",
        "--validation-episodes", "4", "--eval-episodes", "4", "--workers", "1", "--constant", str(tmp_path / "constant.json"),
        "--hp", "n_steps=32", "--hp", "batch_size=64", "--bootstrap-reps", "50",
    ]
    assert cli.main(argv) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["methods"]) == {"residual", "direct"} and set(summary["baselines"]) == {"analytic", "no_arm", "constant"}
    assert summary["methods"]["residual"]["seeds"]["0"]["train_timesteps"] >= 128
    assert set(summary["rliable"]["probability_of_improvement"]) == {"direct", "analytic", "no_arm", "constant"}
    done = json.loads((out / "runs" / "residual-s0" / "done.json").read_text())
    assert [p["steps"] for p in done["curve"]] == sorted(p["steps"] for p in done["curve"]) and len(done["curve"]) >= 2
    assert done["final"]["n"] == 4
    for name in ("curves.png", "rliable.png", "profiles.png", "report.md"):
        assert (out / name).stat().st_size > 0
    # Again: every run is read back from its done.json, nothing is trained or evaluated again.
    stamp = (out / "runs" / "residual-s0" / "done.json").stat().st_mtime_ns
    assert cli.main(argv) == 0
    assert (out / "runs" / "residual-s0" / "done.json").stat().st_mtime_ns == stamp
    # A run recorded but left without checkpoints (a fresh clone of a committed study) trains again.
    run_dir = out / "runs" / "direct-s0"
    for name in ("done.json", "model.zip"):
        (run_dir / name).unlink()
    for path in (run_dir / "checkpoints").iterdir():
        path.unlink()
    assert cli.main(argv) == 0
    assert json.loads((run_dir / "done.json").read_text())["train_timesteps"] >= 128
    # Other settings in the same folder are an error, not a silent mix of two studies.
    with pytest.raises(SystemExit, match="holds a study with other settings"):
        cli.main([*argv[:5], "1", *argv[6:]])


def test_a_tiny_sweep_on_ray_lands_in_the_local_runners_layout(tmp_path):
    pytest.importorskip("ray", reason="the ray backend needs Ray Tune (pip install '.[ray]')")
    pytest.importorskip("rliable", reason="the study's statistics need rliable (pip install '.[study]')")
    (tmp_path / "constant.json").write_text(json.dumps({"action": [0.0, 0.0]}))
    out = tmp_path / "study"
    argv = [
        "study", "--backend", "ray", "--out-dir", str(out), "--methods", "residual", "--seeds", "0", "1", "--timesteps", "64",
        "--checkpoint-freq", "64", "--validation-episodes", "4", "--eval-episodes", "4", "--constant", str(tmp_path / "constant.json"),
        "--hp", "n_steps=32", "--hp", "batch_size=64", "--bootstrap-reps", "50",
    ]
    assert cli.main(argv) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["methods"]["residual"]["seeds"]) == {"0", "1"}
    for seed in (0, 1):
        done = json.loads((out / "runs" / f"residual-s{seed}" / "done.json").read_text())
        assert done["seed"] == seed and done["final"]["n"] == 4 and done["curve"]


def test_a_tiny_v2_study_sets_the_residual_against_v2_s_baselines(tmp_path):
    pytest.importorskip("rliable", reason="the study's statistics need rliable (pip install '.[study]')")
    from lipm_push_env.experiments.study import study_baselines

    assert study_baselines("LipmPush-v1") == ("analytic", "no_arm", "constant")
    assert study_baselines("LipmPush-v2") == ("analytic", "constant", "tuned", "identify", "oracle", "no_arm")
    out = tmp_path / "study"
    argv = [
        "study", "--env-id", "LipmPush-v2", "--methods", "residual", "--out-dir", str(out), "--seeds", "0", "--timesteps", "128",
        "--checkpoint-freq", "64", "--validation-episodes", "4", "--eval-episodes", "4", "--workers", "1",
        "--hp", "n_steps=32", "--hp", "batch_size=64", "--bootstrap-reps", "50",
    ]
    assert cli.main(argv) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["baselines"]) == set(study_baselines("LipmPush-v2"))
    assert json.loads((out / "study.json").read_text())["env_id"] == "LipmPush-v2"
    run = json.loads((out / "runs" / "residual-s0" / "run.json").read_text())
    assert run["config"]["env_id"] == "LipmPush-v2"


def test_a_bad_env_kwarg_is_named_before_anything_runs(tmp_path):
    out = tmp_path / "study"
    for option, message in (("bogus=1", r"unknown argument\(s\) 'bogus'"), ("time_limit_steps=0", "time_limit_steps must be >= 1")):
        with pytest.raises(SystemExit, match=f"lipm-push study: .*{message}"):
            cli.main(["study", "--env-id", "LipmPush-v2", "--out-dir", str(out), "--seeds", "0", "--env-kwarg", option])
    assert not out.exists()
