#!/usr/bin/env bash
# The main job: set up a fresh machine (tests/setup.sh), then show the paper's
# example. With a display, the live viewer opens (keys 1-4 switch method; H for
# help). Headless, the paper's figures and the geodesic curve are rendered
# through EGL to out/*.png and the interpolated placements are printed.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tests/setup.sh
.venv/bin/python examples/paper_example.py
if [ -n "${DISPLAY:-}" ] || [ -n "${WAYLAND_DISPLAY:-}" ]; then
    exec .venv/bin/glinterp view "$@"
fi
mkdir -p out
for method in natural cardinal bezier geodesic; do
    .venv/bin/glinterp render "out/$method.png" --method "$method"
done
echo "demo: no display, so the figures were rendered headless to out/{natural,cardinal,bezier,geodesic}.png"
