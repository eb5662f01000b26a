#!/usr/bin/env bash
# The test command: set up a fresh machine (tests/setup.sh), then run the whole
# suite against the installed package. Extra arguments go to pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tests/setup.sh
# pytest-xvfb starts a virtual X server for the real-window tests.
.venv/bin/python -m pytest "$@"
