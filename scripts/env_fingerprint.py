"""Check that the frozen versions are as they were frozen: a hash of their trajectories where one is
recorded, else (v0) its evaluation's outcomes, episode by episode.

The hash: N seeded episodes (12 for v0, 120 for v1 to v3: :data:`EPISODES`), zero actions in the
even ones and uniform random actions (numpy seed 0) in the odd ones; the SHA-256 covers every
observation and reward bit for bit. Run it before and after a change that should leave the
environments as they are (a speed-up, a cleanup, a visual-only geom): any difference, even in the
last bit of one float, changes the hash, and the shipped policies were trained on the environments
as they were. A changed hash is not a bug in itself (the closed loop amplifies rounding
differences), but then the policies should be retrained and re-evaluated.

    python scripts/env_fingerprint.py [--env-id LipmPush-v2] [--episodes N] [--check] [--outcomes]

The hash also depends on MuJoCo's release (4.1.0 changed contact arithmetic in the last bits)
and on the CPU: with the same code and packages, the Intel Xeon and the AMD EPYC machines this
project runs on hash v0 differently (numpy's float64 kernels for exp, sinh, cosh and the like
differ in the last bit between CPU kinds; both kinds of EPYC seen, with and without AVX-512, hash
alike). :data:`KNOWN` holds, for each frozen version, release and CPU kind, the hash of its
:data:`EPISODES` episodes.

``--check`` compares the hash where :data:`KNOWN` has one for the version, the installed release
and this CPU kind (:func:`cpu_kind`). Where it has none (a new MuJoCo release, another CPU kind),
v0's check compares what does not hang on the last floating-point bit: the outcome of each of the
900 episodes of v0's evaluation (``lipm-push eval --env-id LipmPush-v0``: 300 scenarios, analytic,
residual and no_arm) and their counts per policy and obstacle kind, against :data:`OUTCOMES_FILE`
(recorded where the hash matched); v1's to v3's say that nothing is recorded to compare with
(exit 2). ``--outcomes`` runs v0's outcome comparison whatever is recorded. Exit 0: as frozen;
1: changed (what changed is printed); 2: nothing to compare with.
"""

from __future__ import annotations

import argparse
import collections
import csv
import hashlib
import sys
import tempfile
from pathlib import Path

import mujoco
import numpy as np

from lipm_push_env.envs.registration import make
from lipm_push_env.experiments.benchmark import cpu_model, numpy_dispatch_level

_V0_HASH_4_0 = {
    "Intel Xeon": "8174485f150cc0acb4610c0d6aea74f26cb6bc3b409a400d5a01b34c00eb4c11",
    "AMD EPYC": "3fb931440b3de1cf5092b75a0bc2e8352c221c93deb789c82bbec7689c72994f",
}
KNOWN = {
    "LipmPush-v0": {
        "4.0.0": _V0_HASH_4_0,
        "4.0.1": _V0_HASH_4_0,
        "4.1.0": {
            "Intel Xeon": "50127b0c1b4324832e0d5368ff1c93ba867c6ccc2b1ce0ad507aad26e4482da5",
            "AMD EPYC": "b6fa8c7793c7d914acd5eabfd1c9b1e6a8a2a03bbd1b90a440e7531b792a83dd",
        },
        "4.2.0": {"AMD EPYC": "b6fa8c7793c7d914acd5eabfd1c9b1e6a8a2a03bbd1b90a440e7531b792a83dd"},
    },
    "LipmPush-v1": {
        "4.2.0": {"AMD EPYC": "57ada872c41f14336a78635272c0e1395805d93f79089e425e6b8084be080853"},
    },
    "LipmPush-v2": {
        "4.2.0": {"AMD EPYC": "797d3d6114482db3a179c24226a35c8ca18194f68f1657cbd2b30f7d049d34bc"},
    },
    "LipmPush-v3": {
        "4.2.0": {"AMD EPYC": "105fa53145321d6f4ddc1c8d4ea196c760abb5291dae116ac35b5f9e3bf9bccf"},
    },
}
"""Frozen env id -> MuJoCo release -> {CPU kind (:func:`cpu_kind`) -> the hash of its
:data:`EPISODES` episodes}: the Intel Xeon (2 cores, KVM) where the first policies were trained,
the AMD EPYC (2 cores, KVM). v3's is recorded with its baselines: they were searched on these
trajectories."""
EPISODES = {"LipmPush-v0": 12, "LipmPush-v1": 120, "LipmPush-v2": 120, "LipmPush-v3": 120}
"""Frozen env id -> the episodes its recorded hash covers."""

CPU_KINDS = ("Intel Xeon", "AMD EPYC")


def cpu_kind() -> str:
    """The kind of :data:`CPU_KINDS` this CPU's model name names, else the model name itself."""
    model = cpu_model()
    return next((kind for kind in CPU_KINDS if kind.split()[1] in model and kind.split()[0] in model), model)


ROOT = Path(__file__).resolve().parents[1]
OUTCOMES_FILE = ROOT / "results" / "v0-frozen" / "outcomes.csv"
"""Each episode of v0's evaluation as frozen: policy, scenario id, seed, obstacle kind, outcome, success, steps."""
COMPARED = ("policy", "scenario_id", "seed", "obstacle_kind", "outcome", "is_success")
"""The columns the outcome check compares (``episode_steps`` is kept for the record: a step earlier
or later can come from the last bit)."""


def fingerprint(episodes: int = 12, env_id: str = "LipmPush-v0") -> str:
    env = make(env_id)
    size = env.action_space.shape[0]
    digest = hashlib.sha256()
    rng = np.random.default_rng(0)
    for episode in range(episodes):
        obs, _ = env.reset(seed=episode)
        digest.update(obs.tobytes())
        done = False
        while not done:
            if episode % 2 == 0:
                action = np.zeros(size, np.float32)
            else:
                action = rng.uniform(-1.0, 1.0, size).astype(np.float32)
            obs, reward, terminated, truncated, _ = env.step(action)
            digest.update(obs.tobytes())
            digest.update(np.float64(reward).tobytes())
            done = terminated or truncated
    env.close()
    return digest.hexdigest()


def recorded_hash(env_id: str = "LipmPush-v0") -> str | None:
    """The hash :data:`KNOWN` holds for ``env_id``, the installed MuJoCo release and this CPU kind, or None."""
    return KNOWN[env_id].get(mujoco.__version__, {}).get(cpu_kind())


def evaluation_outcomes(out_dir: Path, workers: int | None = None) -> list[dict[str, str]]:
    """v0's evaluation (``lipm-push eval --env-id LipmPush-v0``, its defaults) run into ``out_dir``:
    each episode's :data:`COMPARED` columns and its steps, sorted by policy and scenario."""
    from lipm_push_env import cli

    argv = ["eval", "--env-id", "LipmPush-v0", "--out-dir", str(out_dir), "--examples", "0", "--no-progress", "--no-resume"]
    if workers is not None:
        argv += ["--workers", str(workers)]
    if cli.main(argv) != 0:
        raise RuntimeError("lipm-push eval --env-id LipmPush-v0 failed")
    return _rows(out_dir / "episodes.csv")


def _rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="", encoding="utf-8") as file:
        rows = [{key: row[key] for key in (*COMPARED, "episode_steps")} for row in csv.DictReader(file)]
    return sorted(rows, key=lambda row: (row["policy"], int(row["scenario_id"])))


def outcome_changes(rows: list[dict[str, str]], frozen: list[dict[str, str]]) -> list[str]:
    """What differs between an evaluation's rows and the frozen ones: the episodes whose compared
    columns differ, and the counts of each outcome per policy and obstacle kind; empty if none."""
    changes = []
    if len(rows) != len(frozen):
        changes.append(f"{len(rows)} episodes, frozen {len(frozen)}")
    for row, then in zip(rows, frozen):
        now, was = tuple(row[k] for k in COMPARED), tuple(then[k] for k in COMPARED)
        if now != was:
            changes.append(f"episode {dict(zip(COMPARED, was))} is now {dict(zip(COMPARED, now))}")

    def counts(table):
        return collections.Counter((r["policy"], r["obstacle_kind"], r["outcome"]) for r in table)

    now, was = counts(rows), counts(frozen)
    for key in sorted(set(now) | set(was)):
        if now[key] != was[key]:
            changes.append(f"{key[0]} on {key[1]}: {key[2]} {was[key]} -> {now[key]}")
    return changes


def check_outcomes(workers: int | None = None) -> int:
    """The outcome check: 0 when every episode of v0's evaluation ends as frozen, else 1."""
    frozen = _rows(OUTCOMES_FILE)
    with tempfile.TemporaryDirectory() as tmp:
        rows = evaluation_outcomes(Path(tmp), workers)
    changes = outcome_changes(rows, frozen)
    steps = sum(a["episode_steps"] != b["episode_steps"] for a, b in zip(rows, frozen))
    if changes:
        print(f"LipmPush-v0 changed: {len(changes)} differences from {OUTCOMES_FILE.name}:", file=sys.stderr)
        for change in changes:
            print(f"  {change}", file=sys.stderr)
        return 1
    print(f"LipmPush-v0's {len(rows)} evaluation episodes end as frozen ({steps} of them a step earlier or later)")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env-id", default="LipmPush-v0", choices=tuple(KNOWN), help="the frozen version to hash (default LipmPush-v0)")
    parser.add_argument("--episodes", type=int, default=None, help="seeded episodes (default: the version's recorded count, 12 for v0, 120 for v1 to v3)")
    parser.add_argument("--check", action="store_true", help="the version as frozen: the recorded hash (for v0 where none is: the evaluation's outcomes)")
    parser.add_argument("--outcomes", action="store_true", help="compare v0's evaluation outcomes with the frozen ones (whatever hash is recorded)")
    args = parser.parse_args(argv)
    if args.outcomes and args.env_id != "LipmPush-v0":
        parser.error("--outcomes compares LipmPush-v0's evaluation only (v1 to v3 are checked by their hashes)")
    if args.outcomes:
        return check_outcomes()
    episodes = EPISODES[args.env_id] if args.episodes is None else args.episodes
    digest = fingerprint(episodes, args.env_id)
    print(digest)
    if not args.check:
        return 0
    expected = recorded_hash(args.env_id)
    where = f"MuJoCo {mujoco.__version__} on {cpu_kind()}"
    if expected is None:
        if args.env_id != "LipmPush-v0":
            print(f"no hash of {args.env_id} recorded for {where}: nothing to compare with", file=sys.stderr)
            return 2
        print(f"no hash recorded for {where}: comparing the evaluation's outcomes", file=sys.stderr)
        return check_outcomes()
    if episodes != EPISODES[args.env_id] or digest != expected:
        print(f"{args.env_id} changed: {where} (numpy {numpy_dispatch_level()}) recorded {expected}", file=sys.stderr)
        return 1
    print(f"{args.env_id} is as frozen ({episodes} episodes, {where})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
