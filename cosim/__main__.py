"""Command line: python -m cosim {list, run, estimate, validate}.

    python -m cosim list
    python -m cosim run [SCENARIO] [--set component.variable=VALUE ...] [--stop-time T] [--step-size H]
    python -m cosim estimate LOG.csv [options]      (offline estimation from a recorded log)
    python -m cosim validate                        (the paper's reference table through the FMU)
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _list(args) -> int:
    from .scenario import list_scenarios, load_scenario

    for name in list_scenarios():
        print(f"{name:28} {load_scenario(name).description}")
    return 0


def _run(args) -> int:
    from . import runner
    from .scenario import load_scenario, parse_assignment

    overrides = dict(parse_assignment(a) for a in args.set)
    if args.stop_time is not None:
        overrides["stop_time"] = args.stop_time
    if args.step_size is not None:
        overrides["step_size"] = args.step_size
    scenario = load_scenario(args.scenario).with_overrides(overrides)
    fmus = runner.built_fmus(args.artifacts)
    result, summary = runner.run(scenario, fmus, progress=not args.no_progress)
    csv_path, png_path = runner.write_outputs(scenario, result, summary, args.artifacts / "results")
    print(runner.report(scenario, summary))
    print(f"wrote {csv_path} and {png_path}")
    return 0


def _validate(args) -> int:
    from . import validate

    return validate.main(args.rest)


def main(argv=None) -> int:
    from .runner import ARTIFACTS
    from .scenario import DEFAULT_SCENARIO

    parser = argparse.ArgumentParser(prog="python -m cosim", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    commands.add_parser("list", help="list the scenarios").set_defaults(handler=_list)

    run = commands.add_parser("run", help="co-simulate a scenario, write CSV + PNG, print the summary")
    run.add_argument("scenario", nargs="?", default=DEFAULT_SCENARIO)
    run.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                     help="override a parameter ('estimator.mu=0.6') or stop_time/step_size")
    run.add_argument("--stop-time", type=float)
    run.add_argument("--step-size", type=float)
    run.add_argument("--artifacts", type=Path, default=ARTIFACTS)
    run.add_argument("--no-progress", action="store_true")
    run.set_defaults(handler=_run)

    validate = commands.add_parser("validate", help="the paper's reference table through the built FMU")
    validate.add_argument("rest", nargs=argparse.REMAINDER)
    validate.set_defaults(handler=_validate)

    try:
        from . import offline
    except ImportError:
        offline = None
    if offline is not None:
        estimate = commands.add_parser("estimate", help="offline estimation from a recorded log (CSV)")
        offline.add_arguments(estimate)
        estimate.set_defaults(handler=offline.run)

    args = parser.parse_args(argv)
    return args.handler(args)


if __name__ == "__main__":
    sys.exit(main())
