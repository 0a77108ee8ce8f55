"""``python -m justin_viser.experiments step|trajectory|push [--out DIR] [--all] [--quick]``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Sequence

from . import push, step, trajectory
from .common import Result, print_metrics

EXPERIMENTS = {
    step.NAME: (step.run, step.StepConfig),
    trajectory.NAME: (trajectory.run, trajectory.TrajectoryConfig),
    push.NAME: (push.run, push.PushConfig),
}


def parse(argv: Sequence[str] | None = None) -> argparse.Namespace:
    """The command line: one experiment, or ``--all``."""
    parser = argparse.ArgumentParser(
        prog="python -m justin_viser.experiments",
        description="Re-run the paper's experiments (Figs. 4-7): CSV, PNG and metrics.",
    )
    parser.add_argument("experiment", nargs="?", choices=list(EXPERIMENTS), help="which experiment")
    parser.add_argument("--all", action="store_true", help="run the three, one after the other")
    parser.add_argument("--out", type=Path, metavar="DIR", help="output folder (default: ./out/<experiment>)")
    parser.add_argument("--quick", action="store_true", help="shorter holds, same physics (the test suite's mode)")
    args = parser.parse_args(argv)
    if args.all == (args.experiment is not None):
        parser.error("name one experiment or give --all")
    return args


def main(argv: Sequence[str] | None = None) -> dict[str, Result]:
    """Run the chosen experiments, print their metrics, return their results by name."""
    args = parse(argv)
    names = list(EXPERIMENTS) if args.all else [args.experiment]
    results = {}
    for name in names:
        run, config = EXPERIMENTS[name]
        results[name] = run(config.quick() if args.quick else config(), args.out or Path("out") / name)
        print_metrics(results[name])
    return results


if __name__ == "__main__":
    main()
