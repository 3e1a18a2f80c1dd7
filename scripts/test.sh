#!/usr/bin/env bash
# The whole test suite: installs missing Debian packages, builds, runs every test with ctest.
# Exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
scripts/build.sh
cd build
ctest --output-on-failure -j2 --timeout 300
