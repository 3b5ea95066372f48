#!/usr/bin/env bash
# Set everything up, build the FMUs, validate against the paper's tables, run the default scenario.
set -euo pipefail
cd "$(dirname "$0")"
bash bootstrap.sh
.venv/bin/python build_fmu.py
.venv/bin/python -m cosim.validate
.venv/bin/python -m cosim run paper_static
