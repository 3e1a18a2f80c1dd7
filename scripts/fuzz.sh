#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan, UBSan) into build-fuzz/ and runs each over its
# seed corpus (fuzz/corpus/<target>/, in the repository) for a bounded time (issue 17).
# Usage: scripts/fuzz.sh [seconds per target, default 60]   (new inputs go to build-fuzz/)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
command -v clang++ >/dev/null || { echo "fuzz: clang++ missing (apt-get install clang libclang-rt-14-dev)" >&2; exit 2; }
mkdir -p build-fuzz
flags=(-std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
       -I src -isystem /usr/include/eigen3)
clang++ "${flags[@]}" fuzz/fuzz_cloud.cpp src/perception/cloud_layout.cpp \
  src/perception/cloud_decode.cpp src/perception/background.cpp -o build-fuzz/fuzz_cloud
for target in cloud; do
  mkdir -p "build-fuzz/corpus_$target"
  echo "fuzz: $target for ${seconds} s" >&2
  "build-fuzz/fuzz_$target" -max_total_time="$seconds" -print_final_stats=1 \
    "build-fuzz/corpus_$target" "fuzz/corpus/$target"
done
