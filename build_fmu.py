"""Build the project's FMUs into artifacts/ and check each with fmpy.validation.

    python build_fmu.py            # all FMUs
    python build_fmu.py --only GripForceEstimator
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent
sys.path[:0] = [str(ROOT / "fmu_src"), str(ROOT)]

from fmpy.validation import validate_fmu  # noqa: E402

from fmubuild.builder import build  # noqa: E402
from fmubuild.specs import fmu_specs  # noqa: E402

ARTIFACTS = ROOT / "artifacts"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--only", action="append", help="model identifier to build (repeatable)")
    parser.add_argument("--dest", type=Path, default=ARTIFACTS, help="output folder (default: artifacts/)")
    args = parser.parse_args(argv)

    failed = False
    for identifier, spec in fmu_specs().items():
        if args.only and identifier not in args.only:
            continue
        fmu = build(spec, args.dest)
        problems = validate_fmu(str(fmu))
        print(f"built {fmu.relative_to(ROOT) if fmu.is_relative_to(ROOT) else fmu}: "
              f"validate_fmu {'clean' if not problems else 'FAILED'}")
        for problem in problems:
            print(f"  {problem}")
        failed |= bool(problems)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
