"""Compare the speed of env.step in two versions of the package, stepped in lockstep in one process.

Wall-clock timings on these machines drift by 2x within an hour, so two bench runs minutes apart
cannot tell a 2% change. Here both versions run in the same process on one core, their envs
alternating step by step (which one goes first alternates too) over the same zero-action
episodes: drift, frequency changes and a busy neighbour hit both alike. Each version is a copy of
the package under its own name (``lipm_ab_base``, ``lipm_ab_new``, with their own assets), so the
two import side by side:

    python scripts/lockstep_ab.py [--base HEAD] [--new WORKTREE] [--env-id LipmPush-v1] [--passes 4]

``--base`` and ``--new`` are git revisions, or ``WORKTREE`` for the files as they are now (the
default of ``--new``). It prints each pass's total env.step time of both and their ratio, then
new / base of the summed per-step minima over the passes. On the EPYC the pass ratios of two
identical versions spread by ~1%; a version with five extra ufunc calls per control period
reads ~1.025. The envs' trajectories should be the same (a change that is bit for bit); where
they differ, the two run different steps and the ratio mixes speed with the episodes' content
(it says so). Wall time only: use ``lipm-push bench`` for the targets, ``instruction_count.py``
for where the instructions go.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = "lipm_push_env"
NAMES = ("lipm_ab_base", "lipm_ab_new")
WORKTREE = "WORKTREE"
_IMPORT = re.compile(rf"\b{PACKAGE}(?=[. ])")


def export(revision: str, name: str, into: Path) -> Path:
    """The package of ``revision`` (a git revision, or :data:`WORKTREE`) as package ``name`` in ``into``.

    Absolute imports of the package are renamed; its assets (the MJCF files, kept beside the
    package in the repository) become the copy's ``assets`` subpackage, as the installed package has them.
    """
    source = ROOT if revision == WORKTREE else into / f"{name}-source"
    if revision != WORKTREE:
        source.mkdir()
        archive = subprocess.run(
            ["git", "-C", str(ROOT), "archive", revision, PACKAGE, "assets"], capture_output=True, check=True
        ).stdout
        subprocess.run(["tar", "-x", "-C", str(source)], input=archive, check=True)
    package = into / name
    shutil.copytree(source / PACKAGE, package, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(source / "assets", package / "assets")
    (package / "assets" / "__init__.py").touch()
    for path in package.rglob("*.py"):
        text = path.read_text()
        renamed = _IMPORT.sub(name, text)
        if renamed != text:
            path.write_text(renamed)
    if revision != WORKTREE:
        shutil.rmtree(source)
    return package


def make_env(name: str, env_id: str):
    """The version's env class with ``env_id``'s registration kwargs (no Gymnasium registry: the two
    versions would register the same ids)."""
    # The package's layout before its layers (``env``, ``registration`` at the top) or after (in ``envs``).
    layer = f"{name}.envs" if importlib.util.find_spec(f"{name}.envs") is not None else name
    env_module = importlib.import_module(f"{layer}.env")
    registration = importlib.import_module(f"{layer}.registration")
    if env_id not in registration.VERSIONS:
        raise ValueError(f"env_id must be one of {tuple(registration.VERSIONS)}, got {env_id!r}")
    return env_module.LipmPushEnv(**registration.VERSIONS[env_id]), registration.MAX_EPISODE_STEPS


def lockstep(envs: dict, max_steps: int, episodes: int, passes: int, report=print) -> dict:
    """Step the envs of ``envs`` (name -> env) in lockstep over zero-action episodes of seeds
    0..episodes-1, ``passes`` times; the figures of the module docstring."""
    import numpy as np

    names = tuple(envs)
    zero = np.zeros(2, dtype=np.float32)
    clock = time.perf_counter
    fastest: dict[tuple[int, int, str], float] = {}
    ratios = []
    same = True
    for index in range(passes):
        totals = dict.fromkeys(names, 0.0)
        for seed in range(episodes):
            observations = {name: env.reset(seed=seed)[0] for name, env in envs.items()}
            done = dict.fromkeys(names, False)
            step = 0
            while not all(done.values()) and step < max_steps:
                order = names if (index + step) % 2 == 0 else names[::-1]
                for name in order:
                    if done[name]:
                        continue
                    tick = clock()
                    observations[name], _, terminated, truncated, _ = envs[name].step(zero)
                    wall = clock() - tick
                    totals[name] += wall
                    key = (seed, step, name)
                    fastest[key] = min(fastest.get(key, wall), wall)
                    done[name] = terminated or truncated
                first, *others = (observations[name] for name in names)
                same = same and all(np.array_equal(first, other) and done[names[0]] == done[n] for other, n in zip(others, names[1:]))
                step += 1
        ratios.append(totals[names[1]] / totals[names[0]])
        report(f"pass {index}: " + ", ".join(f"{name} {totals[name]:.4f} s" for name in names) + f", ratio {ratios[-1]:.4f}")
    sums = {name: sum(wall for (_, _, n), wall in fastest.items() if n == name) for name in names}
    return {"pass_ratios": ratios, "median_pass_ratio": statistics.median(ratios), "minima_s": sums,
            "minima_ratio": sums[names[1]] / sums[names[0]], "same_trajectories": same}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", default="HEAD", help="git revision of the base (default HEAD)")
    parser.add_argument("--new", default=WORKTREE, help=f"git revision of the new version (default {WORKTREE}: the files now)")
    parser.add_argument("--env-id", default="LipmPush-v1")
    parser.add_argument("--episodes", type=int, default=20, help="zero-action episodes per pass, seeds 0.. (default 20, the bench's)")
    parser.add_argument("--passes", type=int, default=4, help="passes over the episodes (default 4)")
    parser.add_argument("--no-pin", action="store_true", help="do not pin the process to one core")
    args = parser.parse_args(argv)
    if args.episodes < 1 or args.passes < 1:
        parser.error("--episodes and --passes must be >= 1")
    if not args.no_pin and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    with tempfile.TemporaryDirectory() as tmp:
        for name, revision in zip(NAMES, (args.base, args.new)):
            export(revision, name, Path(tmp))
        sys.path.insert(0, tmp)
        envs = {}
        for name in NAMES:
            envs[name], max_steps = make_env(name, args.env_id)
        print(f"{args.env_id}: base {args.base}, new {args.new}; {args.episodes} episodes x {args.passes} passes, in lockstep")
        result = lockstep(envs, max_steps, args.episodes, args.passes)
        for env in envs.values():
            env.close()
    print(f"new / base: median of the pass ratios {result['median_pass_ratio']:.4f}; of the summed per-step minima "
          f"{result['minima_ratio']:.4f} ({result['minima_s'][NAMES[1]]:.4f} s / {result['minima_s'][NAMES[0]]:.4f} s)")
    if not result["same_trajectories"]:
        print("the two versions' observations differ: they ran different steps, so the ratio is not speed alone")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
