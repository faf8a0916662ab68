"""The documentation site builds as ``make docs`` builds it: warnings are errors and every
reference into the package resolves (Sphinx's nitpicky mode), so a broken cross-reference in a
docstring or a page fails the suite. One build, ~20-30 s on 2 cores (autodoc imports every module).
"""

from __future__ import annotations

import importlib.util
import pkgutil
import re
import subprocess
import sys
from pathlib import Path

import pytest

import lipm_push_env

ROOT = Path(__file__).resolve().parents[1]
MISSING = [name for name in ("sphinx", "furo", "myst_parser") if importlib.util.find_spec(name) is None]

pytestmark = pytest.mark.skipif(
    bool(MISSING), reason=f"the docs need {', '.join(MISSING)}: pip install -e '.[docs]' (Python 3.11+)"
)


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("docs")
    command = [
        sys.executable, "-m", "sphinx", "-W", "--keep-going", "-n", "-q",
        "-d", str(out / "doctrees"), str(ROOT / "docs"), str(out / "html"),
    ]
    result = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, f"sphinx-build -W -n failed:\n{result.stderr[-6000:]}"
    return out / "html"


def test_the_strict_build_passes_and_every_module_has_its_api_page(site):
    modules = ["lipm_push_env"] + [m.name for m in pkgutil.walk_packages(lipm_push_env.__path__, "lipm_push_env.")]
    missing = [m for m in modules if not (site / "api" / f"{m}.html").is_file()]
    assert not missing, f"modules without an API page: {missing}"
    for page in ("index", "quickstart", "architecture", "environment", "api"):
        assert (site / f"{page}.html").is_file(), page


def test_the_env_docstring_renders_as_markdown(site):
    """LipmPushEnv's docstring stays Markdown (help()); on the site its sections are headings and
    its pipe tables tables, with the tables the module fills in from the code."""
    from lipm_push_env.envs.env import LipmPushEnv

    assert "## Observation Space" in LipmPushEnv.__doc__
    page = (site / "api" / "lipm_push_env.envs.env.html").read_text(encoding="utf-8")
    start = page.index('id="lipm_push_env.envs.env.LipmPushEnv"')
    body = page[start:]
    for section in ("Description", "Action Space", "Observation Space", "Rewards", "Episode End", "Arguments"):
        assert re.search(rf'class="rubric"[^>]*>{section}<', body), section
    assert "## " not in re.sub(r"<[^>]+>", "", body)
    assert body.count("<table") >= 3  # the action table, and the observation and argument tables built from code
    assert "cog_x_stance_m" in body and "time_limit_steps" in body
