"""LipmPush-v0 is frozen: its shipped policy was trained on it, so its trajectories must not move."""

from __future__ import annotations

import sys

import mujoco
import pytest
from repo_scripts import load_script


def _script():
    return load_script("scripts/env_fingerprint.py")


def test_v0_trajectories_hash_as_recorded_for_this_mujoco_release():
    script = _script()
    expected = script.KNOWN.get(mujoco.__version__)
    if expected is None:
        pytest.skip(f"no LipmPush-v0 hash recorded for MuJoCo {mujoco.__version__} (known: {sorted(script.KNOWN)})")
    digest = script.fingerprint(12)
    assert digest in expected, (
        f"LipmPush-v0's hash {digest} on this CPU (numpy {script.numpy_dispatch_level()}) is none of those recorded "
        f"for MuJoCo {mujoco.__version__}: {expected}"
    )


def test_the_check_refuses_a_hash_it_has_not_recorded(monkeypatch, capsys):
    script = _script()
    monkeypatch.setattr(script, "fingerprint", lambda episodes, env_id: "0" * 64)
    monkeypatch.setattr(sys, "argv", ["env_fingerprint.py", "--check"])
    code = script.main()
    if mujoco.__version__ not in script.KNOWN:
        assert code == 2
    else:
        assert code == 1
        assert "LipmPush-v0 changed" in capsys.readouterr().err
