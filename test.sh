#!/usr/bin/env bash
# Set everything up and run the test suite (the tests build the FMUs they check).
set -euo pipefail
cd "$(dirname "$0")"
bash bootstrap.sh
exec .venv/bin/python -m pytest "$@"
