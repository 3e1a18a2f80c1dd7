#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan, UBSan, coverage in every library:
# COBOT_GUARD_FUZZ, fuzz/CMakeLists.txt) into build-fuzz/ and runs each over its seed corpus
# (fuzz/corpus/<target>/, in the repository) for a bounded time (issue 17). New inputs go to
# build-fuzz/corpus_<target>/; a finding stops with the crashing input in the working folder.
# Usage: scripts/fuzz.sh [seconds per target, default 60] [target ...]
#        targets: cloud joint_state wrench config csv (default: all)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
shift || true
targets=("$@")
((${#targets[@]})) || targets=(cloud joint_state wrench config csv)
command -v clang++ >/dev/null || { echo "fuzz: clang++ missing (apt-get install clang libclang-rt-14-dev)" >&2; exit 2; }
cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g" -DCOBOT_GUARD_FUZZ=ON \
  -DCOBOT_GUARD_TESTS=OFF >/dev/null
cmake --build build-fuzz -j2 --target "${targets[@]/#/fuzz_}"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
for target in "${targets[@]}"; do
  mkdir -p "build-fuzz/corpus_$target"
  echo "fuzz: $target for ${seconds} s" >&2
  "build-fuzz/fuzz/fuzz_$target" -max_total_time="$seconds" -timeout=20 -print_final_stats=1 \
    "build-fuzz/corpus_$target" "fuzz/corpus/$target"
done
