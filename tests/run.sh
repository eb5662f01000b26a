#!/usr/bin/env bash
# The test command: set up a fresh machine (tests/setup.sh), then run the whole
# suite against the installed package. Extra arguments go to pytest.
# .venv/bin/pytest does not put the current folder on sys.path, so the
# checkout's glinterp/ cannot shadow the installed one; GLINTERP_TEST_INSTALLED=1
# makes tests/conftest.py refuse to run if it does.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tests/setup.sh
# pytest-xvfb starts a virtual X server for the real-window tests.
GLINTERP_TEST_INSTALLED=1 .venv/bin/pytest "$@"
