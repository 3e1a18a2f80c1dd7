#!/usr/bin/env bash
# Builds and runs bench/manual/human_speed_side_by_side.cpp (bench/README.md): the per-person
# tracker of this tree against the one global fit of commit e90e736 (before issue 13 item 8),
# and against PCL's Euclidean clustering. Needs libbenchmark-dev and, by hand, libpcl-dev.
# Usage: bench/manual/human_speed_side_by_side.sh [benchmark options]
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
out="${TMPDIR:-/tmp}/cobot_guard_hs_side_by_side"
mkdir -p "$out"
rename='s/HumanSpeedTracker/GlobalSpeedTracker/g; s/HumanSpeedParams/GlobalSpeedParams/g; s/HumanSpeedEstimate/GlobalSpeedEstimate/g'
git -C "$root" show e90e736:src/perception/human_speed.hpp | sed "$rename" > "$out/old_hs.hpp"
git -C "$root" show e90e736:src/perception/human_speed.cpp | sed "$rename" |
  sed 's|#include "perception/human_speed.hpp"|#include "old_hs.hpp"|' > "$out/old_hs.cpp"
# voxel_key without the map (and its OctoMap and FCL).
sed -n '/^std::int64_t voxel_key/,/^}/p' "$root/src/perception/human_map.cpp" > "$out/key_body.inc"
{
  echo '#include <cstdint>'
  echo 'namespace cobot_guard {'
  echo 'constexpr std::int64_t kKeyBits = 21;'
  echo 'constexpr std::int64_t kKeyOffset = std::int64_t{1} << (kKeyBits - 1);'
  cat "$out/key_body.inc"
  echo '}'
} > "$out/voxel_key.cpp"
g++ -std=c++20 -O2 -DNDEBUG -I "$out" -I "$root/src" -I /usr/include/eigen3 -I /usr/include/pcl-1.13 \
  "$root/bench/manual/human_speed_side_by_side.cpp" "$out/old_hs.cpp" \
  "$root/src/perception/human_speed.cpp" "$root/src/perception/geometry.cpp" "$out/voxel_key.cpp" \
  -lpcl_segmentation -lpcl_search -lpcl_kdtree -lpcl_common -lbenchmark -lpthread \
  -o "$out/human_speed_side_by_side"
"$out/human_speed_side_by_side" "$@"
