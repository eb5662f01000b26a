#!/usr/bin/env bash
# The main job: set up a fresh machine (tests/setup.sh), then show the paper's
# example. With a display, the live viewer opens (keys 1-5 switch method; H for
# help). Headless, the paper's figure for every method is rendered through EGL
# to out/*.png, with the speed and acceleration plot out/motion.png.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tests/setup.sh
.venv/bin/python examples/paper_example.py
if [ -n "${DISPLAY:-}" ] || [ -n "${WAYLAND_DISPLAY:-}" ]; then
    exec .venv/bin/glinterp view "$@"
fi
mkdir -p out
methods=$(.venv/bin/python -c "import glinterp; print(' '.join(glinterp.METHODS))")
for method in $methods; do
    .venv/bin/glinterp render "out/$method.png" --method "$method"
done
.venv/bin/glinterp plot out/motion.png --quantity both
echo "demo: no display, so the figures were rendered headless to out/{${methods// /,}}.png and out/motion.png"
