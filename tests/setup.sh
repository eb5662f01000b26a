#!/usr/bin/env bash
# Set up a fresh machine for glinterp: the system GL libraries (Mesa's EGL and
# llvmpipe for headless rendering, GLU for the legacy-OpenGL tests, Xvfb for
# real windows), then a fresh virtual environment in .venv with glinterp
# installed from this checkout (a real, non-editable install) with the extras
# the tests use: viewer (moderngl, glfw, pyrr, Pillow), test, plot and gltf,
# then node and the npm packages of tests/js (tests/js/install.sh).
# Used by tests/run.sh and examples/demo.sh; safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."

# glfw's wheel bundles GLFW itself, which loads the X11 client libraries at run time.
packages=(libegl1 libegl-mesa0 libgl1 libgl1-mesa-dri libglu1-mesa xvfb xauth
          libx11-6 libxrandr2 libxinerama1 libxcursor1 libxi6 libxxf86vm1 libxkbcommon0)
python="${PYTHON:-python3}"
# Debian's own python3 ships venv and ensurepip separately.
"$python" -c "import venv, ensurepip" 2>/dev/null || packages+=(python3-venv)
missing=()
for package in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "ok installed" || missing+=("$package")
done
if ((${#missing[@]})); then
    echo "setup: installing system packages: ${missing[*]}"
    sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

echo "setup: creating a fresh virtual environment in .venv with $("$python" --version)"
"$python" -m venv --clear .venv
.venv/bin/python -m pip install -q --upgrade pip
# A build/ left by an earlier build could put files deleted since into the wheel.
rm -rf build
.venv/bin/python -m pip install -q ".[viewer,test,plot,gltf,fast]"
# node, npm and the pinned npm packages (gltf-validator, three) that the glTF
# tests run; they fail rather than skip without them.
bash tests/js/install.sh
