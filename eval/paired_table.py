"""``lipm-push paired`` (:mod:`lipm_push_env.experiments.paired`): policies paired on the same scenarios.

    python eval/paired_table.py BASE.csv:POLICY LABEL=RUN.csv:POLICY [LABEL=RUN.csv:POLICY ...]
"""

import sys

from lipm_push_env import cli

if __name__ == "__main__":
    raise SystemExit(cli.main(["paired", *sys.argv[1:]]))
