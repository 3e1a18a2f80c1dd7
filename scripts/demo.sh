#!/usr/bin/env bash
# The main job on the bundled default: installs missing packages, builds, and runs the demo
# scenario end to end (scenarios/demo.yaml: a UR5e swinging over the table in the default
# cell, a person walking up to it at 1.6 m/s): the real monitor and the simulated cell over
# real DDS on a private domain, then the scenario's expectations. Exit 0 only if they hold.
# More: `build/src/app/cobot-guard run --json scenarios/*.yaml`, or drive a running `serve`
# with `cobot-guard feed --walk` and watch it with `cobot-guard echo /safety/status`.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
scripts/build.sh
exec build/src/app/cobot-guard run scenarios/demo.yaml
