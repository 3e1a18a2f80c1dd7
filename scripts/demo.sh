#!/usr/bin/env bash
# The main job on the bundled default: installs missing packages, builds, starts `serve` on
# config/cells/default.yaml, and shows the fail-safe stop with a short built-in joint-state
# feed: no inputs -> stop; joint states but no human data -> stop; feed ends -> stale -> stop.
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
    --fields mode,speed_scaling,fault_reason | sed 's/^/  /'
}

echo "1. serve is running; nothing publishes joint states or human points yet:"
show
echo "2. the built-in feed publishes /joint_states at 100 Hz for 3 s (still no human data):"
"$bin" feed --config "$cell" --domain "$domain" --duration 3 --rate 100 2>/dev/null &
feed_pid=$!
sleep 1
show
wait $feed_pid
echo "3. the feed has stopped; within the 20 ms timeout the joint states are stale:"
sleep 0.2
show
echo "4. /safety/speed_scaling as a robot driver sees it:"
"$bin" echo /safety/speed_scaling --count 3 --timeout 10 --domain "$domain" | sed 's/^/  /'
kill -TERM $serve_pid
wait $serve_pid
trap - EXIT
echo "serve log:"
sed 's/^/  /' "$log"
rm -f "$log"
