#!/usr/bin/env bash
# Install what the glTF tests run: node and npm (Debian's nodejs and npm
# packages, when missing), then the pinned npm packages of tests/js
# (gltf-validator, three; versions and hashes in package-lock.json) with
# `npm ci`. tests/test_gltf.py fails, never skips, without them. Safe to run again.
set -euo pipefail
cd "$(dirname "$0")"
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
    echo "tests/js/install.sh: installing nodejs and npm"
    sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends nodejs npm
fi
echo "tests/js/install.sh: node $(node --version), npm $(npm --version); npm ci"
npm ci --no-audit --no-fund
