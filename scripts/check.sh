#!/usr/bin/env bash
# The checks CI runs after the test suite (.ci/run): the code is clang-formatted; the unit tests
# pass under AddressSanitizer and UBSan (build-asan/: Debug at -O1, assertions and Eigen's
# allocation check on); the benchmarks build in Release (build-release/, not run); the libFuzzer
# targets run for 30 s each (scripts/fuzz.sh, clang); the ten-minute soak runs against `serve`
# (scripts/soak.py; needs build/ from scripts/test.sh).
# Usage: scripts/check.sh [format|sanitize|bench|fuzz|soak]...   (default: all five)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
source scripts/ccache_env.sh
steps=("$@")
((${#steps[@]})) || steps=(format sanitize bench fuzz soak)
werror=OFF
[[ "${CI:-}" == "true" ]] && werror=ON

for step in "${steps[@]}"; do
  case "$step" in
    format)
      echo "check: clang-format" >&2
      git ls-files -- '*.cpp' '*.hpp' | xargs clang-format --dry-run -Werror
      ;;
    sanitize)
      echo "check: unit tests under ASan and UBSan" >&2
      cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g" \
        -DCOBOT_GUARD_SANITIZE=ON -DCOBOT_GUARD_WERROR="$werror" >/dev/null
      cmake --build build-asan -j2
      # Leaks are reported at exit; a UBSan finding aborts the test (-fno-sanitize-recover).
      # The bundled scenarios run in the main suite; here every other test, and of
      # test_scenario (whose other cases run whole scenarios, minutes under ASan) the loader's.
      export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
      export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
      (cd build-asan &&
        ctest --output-on-failure -j2 --timeout 600 -E '^(scenario_.*|test_scenario)$' &&
        tests/test_scenario --gtest_filter='Scenario.BundledFiles*:Scenario.BadFields*:Scenario.Zigzag*')
      ;;
    bench)
      echo "check: the benchmarks build (Release)" >&2
      cmake -S . -B build-release -DCMAKE_BUILD_TYPE=Release -DCOBOT_GUARD_BENCHMARKS=ON \
        -DCOBOT_GUARD_TESTS=OFF -DCOBOT_GUARD_WERROR="$werror" >/dev/null
      cmake --build build-release -j2 --target bench_model bench_pipeline e2e_latency
      ;;
    fuzz)
      echo "check: the fuzz targets, 30 s each (scripts/fuzz.sh)" >&2
      bash scripts/fuzz.sh 30
      ;;
    soak)
      echo "check: the ten-minute soak (scripts/soak.py)" >&2
      [[ -x build/src/app/cobot-guard ]] || { echo "check: soak needs build/ (scripts/test.sh)" >&2; exit 2; }
      python3 scripts/soak.py --minutes 10 --seed 11 --out build/soak
      ;;
    *)
      echo "check: unknown step '$step' (format, sanitize, bench, fuzz, soak)" >&2
      exit 2
      ;;
  esac
done
