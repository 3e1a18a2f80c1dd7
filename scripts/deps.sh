#!/usr/bin/env bash
# Installs the Debian 12 packages cobot-guard needs, if any is missing. Idempotent.
# Runs `apt-get update` first, then `apt-get install -y`, only when something is missing.
set -euo pipefail

packages=(
  # toolchain
  g++ make cmake pkg-config ccache clang-format
  # libraries (see docs/architecture.md for who links what)
  libeigen3-dev libfcl-dev liboctomap-dev
  cyclonedds-dev cyclonedds-tools
  libssl-dev  # SHA-256 of the configuration in the audit log
  openssl  # `security init` makes the DDS Security keystore with its command line
  libsystemd-dev  # sd_notify: serve as a systemd service (Type=notify, watchdog)
  systemd  # systemd-analyze verifies the installed unit in a test
  iproute2  # ip netns: test_netns runs the camera and the monitor as two hosts
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libspdlog-dev
  # tests and benchmarks (KDL is a test-only oracle)
  libgtest-dev libgmock-dev libbenchmark-dev liborocos-kdl-dev
  clang libclang-rt-14-dev  # the libFuzzer targets (scripts/fuzz.sh)
  bsdutils  # `script`: a pseudo terminal for the progress-bar test (essential, listed anyway)
  python3   # the soak (scripts/soak.py) and the productivity table (scripts/productivity.py)
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

if ((${#missing[@]})); then
  echo "deps: installing ${missing[*]}" >&2
  sudo_cmd=()
  [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y --no-install-recommends "${missing[@]}"
fi
