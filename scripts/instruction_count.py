"""Count the instructions of an env step, in the physics and around it: a speed figure that does not drift.

Wall-clock timings on these machines drift by 2x within an hour, so a change that saves 3% of
the Python around the physics cannot be seen by ``lipm-push bench``. Instruction counts under
valgrind's callgrind are the same from run to run (to ~0.2%), so two versions of the code
compare closely, in the same or in different sessions:

    python scripts/instruction_count.py [--env-id LipmPush-v1] [--episodes 2]

It runs the zero-action episodes of seeds 0..episodes-1 under callgrind, and once more only
their resets, and prints per env step the instructions inside ``mj_step`` (the physics), the
rest (Python, numpy and the other MuJoCo calls of the control loop and the env) and the ratio
total / physics, the instruction-count analogue of the bench's env.step / physics. Resets,
imports and the model's compilation cancel out in the difference of the two runs. An
instruction is not a nanosecond (the physics runs more instructions per cycle than the
interpreter, and cache misses count for nothing), so the ratio is not the bench's: use it to
compare versions, the bench for the targets. Needs valgrind (``apt install valgrind``);
~1 min per episode.

``--bytecodes`` counts instead the Python bytecodes an env step executes, by module and by
function (``sys.settrace``'s opcode events; no valgrind, a few seconds): where the interpreter's
share goes.
"""

from __future__ import annotations

import argparse
import collections
import os
import re
import shutil
import subprocess
import sys
import tempfile

_TOTALS = re.compile(r"^\s*([\d,]+)\s.*PROGRAM TOTALS")
_MJ_STEP = re.compile(r"^\s*([\d,]+)\s.*:mj_step\s")


def workload(env_id: str, episodes: int, resets_only: bool) -> int:
    """Run the episodes (or only their resets); return the env steps taken."""
    from lipm_push_env.envs.registration import make
    from lipm_push_env.experiments.benchmark import zero_action_episodes

    env = make(env_id)
    if resets_only:
        for seed in range(episodes):
            env.reset(seed=seed)
        steps = 0
    else:
        steps = zero_action_episodes(env, range(episodes))[0]
    env.close()
    return steps


class _BytecodeCounter:
    """Counts the Python bytecodes of the frames called while enabled (``sys.settrace``'s opcode
    events), by (module file, function); :func:`~lipm_push_env.experiments.benchmark.zero_action_episodes`
    enables it around each env step."""

    def __init__(self):
        self.per_function: collections.Counter = collections.Counter()
        self.calls: collections.Counter = collections.Counter()

    def _trace(self, frame, event, arg):
        code = frame.f_code
        if code is _BytecodeCounter.disable.__code__:  # the counter's own exit, not the step's
            return None
        key = (os.path.basename(code.co_filename), code.co_name)
        if event == "call":
            frame.f_trace_opcodes = True
            self.calls[key] += 1
        elif event == "opcode":
            self.per_function[key] += 1
        return self._trace

    def enable(self) -> None:
        sys.settrace(self._trace)

    def disable(self) -> None:
        sys.settrace(None)


def bytecodes(env_id: str, episodes: int, top: int) -> str:
    """Python bytecodes executed per env step (``sys.settrace`` with opcode events), by module and
    by function: where the interpreter's share of the instructions goes, without valgrind."""
    from lipm_push_env.envs.registration import make
    from lipm_push_env.experiments.benchmark import zero_action_episodes

    env = make(env_id)
    counter = _BytecodeCounter()
    steps = zero_action_episodes(env, range(episodes), counter)[0]
    env.close()
    per_function, calls = counter.per_function, counter.calls
    total = sum(per_function.values())
    per_module: collections.Counter = collections.Counter()
    for (module, _), count in per_function.items():
        per_module[module] += count
    lines = [f"{env_id}, {episodes} zero-action episodes, {steps} env steps: {total / steps:,.0f} bytecodes per env step"]
    lines += [f"  {100 * count / total:5.1f}%  {module}" for module, count in per_module.most_common(top)]
    lines.append("  by function (bytecodes per env step, calls per env step):")
    lines += [
        f"  {100 * count / total:5.1f}%  {module}:{name} ({count / steps:,.0f}, {calls[(module, name)] / steps:.1f} calls)"
        for (module, name), count in per_function.most_common(top)
    ]
    return "\n".join(lines)


def _count(annotated: str) -> tuple[int, int]:
    """(all instructions, those inside mj_step) from ``callgrind_annotate --inclusive=yes``."""
    total = physics = None
    for line in annotated.splitlines():
        if total is None and (m := _TOTALS.match(line)):
            total = int(m.group(1).replace(",", ""))
        elif physics is None and (m := _MJ_STEP.match(line)):
            physics = int(m.group(1).replace(",", ""))
    if total is None:
        raise RuntimeError("callgrind_annotate printed no PROGRAM TOTALS line")
    return total, physics or 0


def _start(args: argparse.Namespace, resets_only: bool, out: str) -> subprocess.Popen:
    """The workload (the episodes, or only their resets) started under callgrind, writing to ``out``."""
    command = [
        "valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
        sys.executable, os.path.abspath(__file__), "--workload", "--env-id", args.env_id, "--episodes", str(args.episodes),
    ] + (["--resets-only"] if resets_only else [])
    # A fixed hash seed: string hashes decide dict and set layouts, which move the count by ~1%;
    # one BLAS thread: idle threads spin, for as long as the scheduler lets them.
    environment = {**os.environ, "PYTHONHASHSEED": "0", "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    return subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=environment)


def _finish(run: subprocess.Popen, out: str) -> tuple[int, int, int]:
    """(env steps, instructions, instructions in mj_step) of a workload run by :func:`_start`."""
    stdout, stderr = run.communicate()
    if run.returncode != 0:
        raise RuntimeError(f"the workload failed under valgrind:\n{stderr[-2000:]}")
    steps = int(stdout.strip().splitlines()[-1])
    annotated = subprocess.run(["callgrind_annotate", "--inclusive=yes", out], capture_output=True, text=True, check=True).stdout
    return (steps, *_count(annotated))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env-id", default="LipmPush-v1")
    parser.add_argument("--episodes", type=int, default=2, help="zero-action episodes, seeds 0.. (default 2)")
    parser.add_argument(
        "--bytecodes", action="store_true",
        help="count Python bytecodes per env step by module and function instead (no valgrind)",
    )
    parser.add_argument("--top", type=int, default=15, help="modules and functions --bytecodes lists (default 15)")
    parser.add_argument("--workload", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--resets-only", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error(f"--episodes must be >= 1, got {args.episodes}")
    if args.bytecodes:
        print(bytecodes(args.env_id, args.episodes, args.top))
        return 0
    if args.workload:
        print(workload(args.env_id, args.episodes, args.resets_only))
        return 0
    missing = [tool for tool in ("valgrind", "callgrind_annotate") if shutil.which(tool) is None]
    if missing:
        print(f"needs {' and '.join(missing)} (apt install valgrind)", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as out_dir:
        outs = [os.path.join(out_dir, name) for name in ("episodes", "resets")]
        runs = [_start(args, resets_only, out) for resets_only, out in zip((False, True), outs)]  # side by side
        (steps, total, physics), (_, total_resets, physics_resets) = (_finish(run, out) for run, out in zip(runs, outs))
    physics_per_step = (physics - physics_resets) / steps
    rest_per_step = (total - total_resets) / steps - physics_per_step
    print(
        f"{args.env_id}, {args.episodes} zero-action episodes, {steps} env steps; instructions per env step: "
        f"physics (mj_step) {physics_per_step:,.0f}, the rest {rest_per_step:,.0f}, "
        f"total / physics {(physics_per_step + rest_per_step) / physics_per_step:.3f}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
