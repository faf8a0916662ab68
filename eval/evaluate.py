"""Compare the analytic controller, the residual policy and the no-arm baseline on stop-success.

    python eval/evaluate.py [--out-dir runs/eval] [--episodes 300] [--model-dir DIR] ...

The same as ``lipm-push eval``: every policy runs the same seeded, stratified scenario set and
the report (``report.html``, ``report.md``, ``episodes.csv``/``.json``, heatmaps, example
trajectories) goes to ``--out-dir``. Without ``--model-dir`` the residual policy shipped with the
package is evaluated. An interrupted run resumes where it stopped. The logic lives in
:mod:`lipm_push_env.experiments.episodes` and :mod:`lipm_push_env.experiments.evaluation_cli`, which runs
:mod:`lipm_push_env.experiments.evaluation`, :mod:`lipm_push_env.experiments.stats` and :mod:`lipm_push_env.experiments.report`.
"""

from __future__ import annotations

import sys

from lipm_push_env import cli

if __name__ == "__main__":
    raise SystemExit(cli.main(["eval", *sys.argv[1:]]))
