"""The wheel: a plain, non-editable install ships the model files and the package finds them."""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(out), str(ROOT)],
        check=True,
    )
    (path,) = out.glob("lipm_push_env-*.whl")
    return path


def test_wheel_ships_the_model_files(wheel):
    names = zipfile.ZipFile(wheel).namelist()
    shipped = {Path(n).name for n in names if n.startswith("lipm_push_env/assets/")}
    in_repo = {p.name for p in (ROOT / "assets").glob("*.xml")}
    assert in_repo, "assets/ holds no MJCF file"
    assert in_repo <= shipped


def test_installed_wheel_imports_and_finds_assets(wheel, tmp_path):
    target = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(target), str(wheel)], check=True
    )
    probe = (
        "import sys; sys.path.insert(0, sys.argv[1]);"
        "import lipm_push_env, lipm_push_env.lipm;"
        "from importlib.resources import files;"
        "assert lipm_push_env.__file__.startswith(sys.argv[1]), lipm_push_env.__file__;"
        "print(sorted(p.name for p in files('lipm_push_env.assets').iterdir() if p.name.endswith('.xml')))"
    )
    # Run outside the repository so that the source tree cannot be imported by accident.
    result = subprocess.run(
        [sys.executable, "-c", probe, str(target)], cwd=tmp_path, check=True, capture_output=True, text=True
    )
    assert "biped.xml" in result.stdout
