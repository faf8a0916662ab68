"""Where env.step's time goes inside the control loop, line by line, with the caches as they are.

cProfile's cost per call inflates the Python's share, and timing a function alone in a loop
understates it: inside the env the control period's Python runs ~4x slower than the same code
timed warm (MuJoCo's step evicts it between periods). This script samples instead: every
``--interval-ms`` of wall time (``signal.setitimer(ITIMER_REAL)``, a high-resolution timer; the
CPU-time timer ticks only every few ms here) a handler notes the running line and the functions
above it, while ``env.step`` runs, over zero-action episodes. Python runs a handler between
bytecodes, so the time inside a C call (``mj_step``, a numpy call) lands on the line that made it
(one sample per call at most, however long: keep the interval above a control period's physics):

    python scripts/loop_profile.py [--env-id LipmPush-v1] [--episodes 20] [--passes 3] [--top 30]

It prints the lines (self) and the functions (callees included) by their share of the samples.
Sampling at 0.3 ms over the bench's 20 v1 episodes gives ~4,000 samples a pass: shares below
~0.3% are noise. Unix only (``setitimer``); it uses SIGALRM for the run.
"""

from __future__ import annotations

import argparse
import collections
import signal
import sys
from pathlib import Path


def _where(filename: str) -> str:
    """A source file's name as the report prints it: from the package (or the standard library) on."""
    parts = Path(filename).parts
    for anchor in ("lipm_push_env", "gymnasium", "numpy"):
        if anchor in parts:
            return "/".join(parts[parts.index(anchor):])
    return Path(filename).name


def _name(code) -> str:
    """A function's qualified name (``TimeLimit.step``; Python 3.10 has only the bare name)."""
    return getattr(code, "co_qualname", code.co_name)


class LineSampler:
    """Counts, while enabled, the running line and the functions on the stack at each SIGALRM.

    A context manager: entering installs the handler and starts the timer, leaving puts back the
    handler and the timer that were there. :meth:`enable` and :meth:`disable` bracket the code to measure (as
    :func:`~lipm_push_env.experiments.benchmark.zero_action_episodes` does around each env step).
    """

    def __init__(self, interval_s: float = 0.0003):
        if not interval_s > 0:
            raise ValueError(f"interval_s must be > 0, got {interval_s!r}")
        self.interval_s = float(interval_s)
        self.lines: collections.Counter = collections.Counter()
        """(code object, line number) -> samples with that line running."""
        self.functions: collections.Counter = collections.Counter()
        """code object -> samples with it on the stack."""
        self.samples = 0
        self._active = False
        self._busy = False
        self._previous = None
        self._previous_timer = (0.0, 0.0)

    def enable(self) -> None:
        self._active = True

    def disable(self) -> None:
        self._active = False

    def _sample(self, signum, frame) -> None:
        # Cheap and plain: a signal can arrive while the handler runs (it then runs again inside
        # it), so the handler only counts code objects; names are made by the report.
        if not self._active or frame is None or self._busy:
            return
        self._busy = True
        try:
            self.samples += 1
            self.lines[(frame.f_code, frame.f_lineno)] += 1
            seen = set()
            while frame is not None:
                code = frame.f_code
                if code not in seen:  # a recursive function counts once per sample
                    seen.add(code)
                    self.functions[code] += 1
                frame = frame.f_back
        finally:
            self._busy = False

    def __enter__(self) -> LineSampler:
        if not hasattr(signal, "setitimer"):
            raise RuntimeError("sampling needs signal.setitimer (Unix)")
        self._previous = signal.signal(signal.SIGALRM, self._sample)
        self._previous_timer = signal.setitimer(signal.ITIMER_REAL, self.interval_s, self.interval_s)
        return self

    def __exit__(self, *exc) -> None:
        # Put back any timer that was running (e.g. pytest-timeout's), its delay as it was on entry.
        signal.setitimer(signal.ITIMER_REAL, *self._previous_timer)
        signal.signal(signal.SIGALRM, self._previous if self._previous is not None else signal.SIG_DFL)
        self._active = False


def report(sampler: LineSampler, top: int = 30) -> str:
    """The lines and the functions with the most samples, as percentages of all samples taken."""
    if sampler.samples == 0:
        raise RuntimeError("no samples: the sampled code ran shorter than the interval")
    total = sampler.samples
    lines = [f"{total} samples while enabled (around each env step); lines (self):"]
    lines += [
        f"  {100 * n / total:5.1f}%  {_where(code.co_filename)}:{line} ({_name(code)})"
        for (code, line), n in sampler.lines.most_common(top)
    ]
    lines.append("functions (callees included):")
    lines += [
        f"  {100 * n / total:5.1f}%  {_where(code.co_filename)}:{_name(code)}" for code, n in sampler.functions.most_common(top)
    ]
    return "\n".join(lines)


def sample_episodes(env_id: str, episodes: int, passes: int, interval_s: float) -> LineSampler:
    """Zero-action episodes of seeds 0..episodes-1 (after one warm-up episode), ``passes`` times, sampled."""
    from lipm_push_env.envs.registration import make
    from lipm_push_env.experiments.benchmark import zero_action_episodes

    env = make(env_id)
    try:
        zero_action_episodes(env, range(1))  # the cached start and first-call costs, not sampled
        with LineSampler(interval_s) as sampler:
            for _ in range(passes):
                zero_action_episodes(env, range(episodes), profiler=sampler)
    finally:
        env.close()
    return sampler


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env-id", default="LipmPush-v1")
    parser.add_argument("--episodes", type=int, default=20, help="zero-action episodes, seeds 0.. (default 20, the bench's)")
    parser.add_argument("--passes", type=int, default=3, help="times the episodes are run (default 3)")
    parser.add_argument("--interval-ms", type=float, default=0.3, help="wall time between samples (default 0.3 ms)")
    parser.add_argument("--top", type=int, default=30, help="lines and functions listed (default 30)")
    args = parser.parse_args(argv)
    for name in ("episodes", "passes", "top"):
        if getattr(args, name) < 1:
            parser.error(f"--{name} must be >= 1")
    if not args.interval_ms > 0:
        parser.error("--interval-ms must be > 0")
    sampler = sample_episodes(args.env_id, args.episodes, args.passes, args.interval_ms / 1000.0)
    print(f"{args.env_id}, {args.episodes} zero-action episodes x {args.passes} passes, a sample every {args.interval_ms} ms")
    print(report(sampler, args.top))
    return 0


if __name__ == "__main__":
    sys.exit(main())
