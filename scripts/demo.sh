#!/usr/bin/env bash
# The main job on the bundled default: installs missing packages, builds, starts `serve` on
# config/cells/default.yaml (UR5e, overhead depth sensor) and drives it with the built-in feed
# (`cobot-guard feed --walk`): joint states at 100 Hz and a person walking from 2.6 m to 1.1 m
# from the robot base, towards the arm. It shows, from /safety/status: the fail-safe stop
# before any input, full speed while the person is far, the protective stop once the distance
# falls below S_p, and the latched fault stop when the feed ends (inputs go stale).
# DDS stays on loopback (config/cyclonedds.xml). Domain: $COBOT_GUARD_DEMO_DOMAIN or 77.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
scripts/build.sh
bin=build/src/app/cobot-guard
cell=config/cells/default.yaml
domain=${COBOT_GUARD_DEMO_DOMAIN:-77}
log=$(mktemp -t cobot-guard-serve.XXXXXX)

"$bin" serve --config "$cell" --domain "$domain" 2>"$log" &
serve_pid=$!
trap 'kill -TERM $serve_pid 2>/dev/null || true; wait $serve_pid 2>/dev/null || true; rm -f "$log"' EXIT

show() {  # one status sample, reduced to what the demo is about
  "$bin" echo /safety/status --count 1 --timeout 10 --domain "$domain" \
    --fields mode,speed_scaling,min_distance_m,protective_distance_m,robot_speed_m_per_s,fault_reason | sed 's/^/  /'
}

echo "1. serve is running; nothing publishes joint states or human points yet:"
show
echo "2. the built-in feed: joint states at 100 Hz, a person walking towards the robot (10 s):"
"$bin" feed --config "$cell" --domain "$domain" --duration 10 --rate 100 --walk 2>/dev/null &
feed_pid=$!
for t in 1 2 3 4 5 6 7 8; do
  sleep 1
  echo " t=${t}s:"
  show
done
wait $feed_pid
echo "3. the feed has stopped: the inputs are stale, the fault stop latches (reset needed):"
sleep 0.3
show
kill -TERM $serve_pid
wait $serve_pid
trap - EXIT
echo "serve log:"
sed 's/^/  /' "$log"
rm -f "$log"
