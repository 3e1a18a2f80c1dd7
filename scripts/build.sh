#!/usr/bin/env bash
# Configures and builds cobot-guard in build/ (RelWithDebInfo, ccache, -j2). Idempotent.
# Usage: scripts/build.sh [extra cmake -D options]
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/ccache_env.sh
werror=OFF
[[ "${CI:-}" == "true" ]] && werror=ON
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCOBOT_GUARD_WERROR="$werror" "$@" >/dev/null
cmake --build build -j2
