"""LipmPush-v0 is frozen: its shipped policy was trained on it, so its trajectories must not move."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import mujoco
import pytest

SCRIPT = Path(__file__).resolve().parent.parent / "scripts" / "env_fingerprint.py"


def _script():
    spec = importlib.util.spec_from_file_location("env_fingerprint", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_v0_trajectories_hash_as_recorded_for_this_mujoco_release():
    script = _script()
    expected = script.KNOWN.get(mujoco.__version__)
    if expected is None:
        pytest.skip(f"no LipmPush-v0 hash recorded for MuJoCo {mujoco.__version__} (known: {sorted(script.KNOWN)})")
    assert script.fingerprint(12) == expected
