#!/usr/bin/env python3
"""Soak test (issue 17): long random scenarios against a separate `serve` in lockstep.

Each segment is one generated scenario (docs/formats.md) of up to 600 s of simulated time in
the bundled default cell: the demo's sweep on a loop, people walking in from outside the
monitored volume to random places beside the robot, standing, reaching into the sweep and
walking out again (seeded), and faults of every kind the scenario format has for a cell
without hand guiding, of every sensor or of one, at random times, each followed by the
operator's reset. The scenario asserts what the standard asks of every moment (no contact while
the robot moves, the separation kept against the simulated robot's true stop, a stop whenever a
person is within S_p at standstill) and, for each fault, the stop within the bound its bundled
scenario derives, a latched fault stop until the reset and none after it until the next fault.

`serve --sim-time` runs as its own process on a private DDS domain and `replay` drives the
segment against it; the monitor's resident memory (VmRSS of the serve process) is sampled
every few seconds of wall time. A segment passes when replay's expectations all hold and it
exits 0, serve stays up, and serve's resident memory over the last three quarters of the
segment grows by at most --rss-growth-kib (a leak grows linearly; the first quarter is the
warm-up: the map's and the tracker's buffers are sized at start, but pages are touched as they
are first used); the slope of VmRSS over that part is printed.

Usage:
  scripts/soak.py [--minutes 60] [--segment-s 600] [--seed 1] [--out build/soak]
  scripts/soak.py --minutes 10        # the ten-minute variant
Exit code 0 only if every segment passes. Needs a built build/src/app/cobot-guard.
"""

import argparse
import glob
import json
import math
import os
import random
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CLI = os.path.join(ROOT, "build", "src", "app", "cobot-guard")

# The default cell's monitored volume is [-2.5, 2.5] x [-2.5, 2.5] m; the table is
# [-0.6, 0.6] x [-0.4, 0.4] m. People stand at least this far from the table's edge.
TABLE_HALF = (0.6, 0.4)
KEEP_OFF_TABLE_M = 0.3

# Fault kinds and the stop bound each bundled scenario derives (scenarios/<file>.yaml: the
# input's timeout, a frame or a heartbeat, the robot's step), for a fault of every sensor and,
# for the cloud and sensor faults, of one sensor (None: the kind has no sensor).
FAULTS = {
    # kind: (every sensor, one sensor)
    "drop_joint_states": (0.15, None),    # joint_dropout.yaml
    "nan_joint_state": (0.05, None),      # nan_joint.yaml
    "wrong_joint_count": (0.05, None),    # refused on arrival as a NaN is (validate_joint_state)
    "out_of_order_stamps": (0.05, None),  # out_of_order_stamps.yaml
    "drop_points": (0.25, 0.175),         # sensor_dropout.yaml; camera_dropout.yaml
    "freeze_points": (0.25, 0.175),       # frozen_points.yaml; camera_frozen.yaml
    "empty_points": (0.1, 0.1),           # empty_points.yaml (one sensor; every one is no later)
    "oversized_points": (0.1, 0.1),       # a frame refused when it arrives, as empty_points'
    "cover_sensor": (0.1, 0.1),           # cover_sensor.yaml (one sensor; likewise)
    "blind_sensor": (0.1, 0.1),           # blind_sensor.yaml (one sensor; likewise)
}
SENSORS = ("overhead", "opposite")  # the default cell's

def outside_point(rng):
    """A point 0.3 m outside the monitored volume on a random side."""
    side = rng.randrange(4)
    s = rng.uniform(-2.2, 2.2)
    return [(-2.8, s), (2.8, s), (s, -2.8), (s, 2.8)][side]


def place_beside_robot(rng):
    """A standing place 0.3 to 1.6 m from the table's edge, inside the volume."""
    while True:
        r = rng.uniform(0.9, 2.0)
        a = rng.uniform(-math.pi, math.pi)
        x, y = r * math.cos(a), r * math.sin(a)
        if abs(x) > TABLE_HALF[0] + KEEP_OFF_TABLE_M or abs(y) > TABLE_HALF[1] + KEEP_OFF_TABLE_M:
            return x, y


def yaw_to(a, b):
    return math.degrees(math.atan2(b[1] - a[1], b[0] - a[0]))


def person(rng, pid, duration_s):
    """Keyframes and reaches of one person coming and going until the end."""
    keys, reaches = [], []
    t = rng.uniform(0.5, 10.0)
    at = outside_point(rng)
    keys.append((0.0, at, 0.0))
    keys.append((t, at, 0.0))
    while True:
        place = place_beside_robot(rng)
        speed = rng.uniform(0.8, 1.6)
        walk = math.dist(at, place) / speed
        if t + walk + 30.0 > duration_s:
            break
        yaw = yaw_to(at, place)
        keys.append((t + walk, place, yaw))
        t += walk
        stand = rng.uniform(1.0, 8.0)
        if rng.random() < 0.6:  # a reach towards the robot while standing
            toward = (-place[0], -place[1])
            n = math.hypot(*toward)
            reach_t = t + rng.uniform(0.2, max(0.3, stand - 1.0))
            target = [place[0] + 0.6 * toward[0] / n, place[1] + 0.6 * toward[1] / n,
                      rng.uniform(0.9, 1.4)]
            hand = rng.choice(["left", "right"])
            reaches.append((reach_t, target, hand))
            reaches.append((reach_t + rng.uniform(0.6, 2.0), None, hand))
        keys.append((t + stand, place, yaw))
        t += stand
        out = outside_point(rng)
        walk = math.dist(place, out) / speed
        keys.append((t + walk, out, yaw_to(place, out)))
        t += walk + rng.uniform(1.0, 10.0)
        at = out
        keys.append((t, at, 0.0))
    lines = [f"  - id: {pid}", f"    height_m: {rng.uniform(1.5, 1.95):.2f}", "    keyframes:"]
    last_t = -1.0
    for (kt, (x, y), yaw) in keys:
        if kt <= last_t:
            continue
        lines.append(f"      - {{t_s: {kt:.3f}, xy_m: [{x:.3f}, {y:.3f}], yaw_deg: {yaw:.1f}}}")
        last_t = kt
    # A reach may only end after it began, and must not overlap the next.
    reaches = [r for r in reaches if r[0] < duration_s - 1.0]
    if reaches:
        lines.append("    reach:")
        for (rt, target, hand) in reaches:
            if target is None:  # the arm lowered
                lines.append(f"      - {{t_s: {rt:.3f}, hand: {hand}}}")
            else:
                lines.append(f"      - {{t_s: {rt:.3f}, target_m: [{target[0]:.3f}, "
                             f"{target[1]:.3f}, {target[2]:.3f}], hand: {hand}}}")
    return lines


def scenario(seed, duration_s, people):
    rng = random.Random(seed)
    out = [
        f"# Generated by scripts/soak.py (seed {seed}); docs/testing.md, \"Soak\".",
        f"name: soak_{seed}",
        f"description: \"Soak: {people} people coming and going, reaches, faults and resets\"",
        f"cell: {os.path.join(ROOT, 'config', 'cells', 'default.yaml')}",
        f"duration_s: {duration_s:.1f}",
        f"seed: {seed}",
        "sensor:",
        "  labels: true",
        "robot:",
        "  trajectory:",
        "    - {t_s: 0.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}",
        "    - {t_s: 2.0, q: [1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}",
        "    - {t_s: 4.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}",
        "  loop: true",
        "humans:",
    ]
    for p in range(people):
        out += person(rng, f"p{p}", duration_s)
    # Faults every 20 to 60 s, each kind in turn in a shuffled order, of every sensor or of one
    # (half and half where the kind has a sensor), then a reset 0.5 s after the fault ends (a
    # latched fault needs it; the inputs are good again by then). Each fault must stop the
    # robot within its bound and latch: fault_stop from the bound until the reset, whether or
    # not somebody near the robot had it stopped already (a protective stop is another mode),
    # and no fault_stop from just after the reset until the next fault (the reset is taken).
    # The operator's reset of serve's start interlock (its audit log is new: no record of how a
    # monitor before it ended), once every input has arrived.
    faults, resets, expects = [], [1.0], []
    kinds = list(FAULTS)
    t = rng.uniform(15.0, 30.0)
    i = 0
    while t + 5.0 < duration_s:
        if i % len(kinds) == 0:
            rng.shuffle(kinds)
        kind = kinds[i % len(kinds)]
        every, one = FAULTS[kind]
        sensor = rng.choice(SENSORS) if one is not None and rng.random() < 0.5 else None
        bound = one if sensor else every
        dur = rng.uniform(0.2, 1.5)
        extra = f", sensor: {sensor}" if sensor else ""
        faults.append(f"  - {{t_s: {t:.3f}, kind: {kind}, duration_s: {dur:.3f}{extra}}}")
        reset = t + dur + 0.5
        resets.append(reset)
        note = f"{kind} of {sensor}" if sensor else kind
        expects.append(f"  - {{kind: stopped_within, after_s: {t:.3f}, within_s: {bound}}}"
                       f"  # {note}")
        expects.append(f"  - {{kind: mode_is, from_s: {t + bound:.3f}, to_s: {reset - 0.01:.3f}, "
                       f"mode: fault_stop}}")
        t_next = t + dur + rng.uniform(20.0, 60.0)
        quiet_to = min(t_next, duration_s) - 0.01
        expects.append(f"  - {{kind: mode_never, from_s: {reset + 0.05:.3f}, "
                       f"to_s: {quiet_to:.3f}, mode: fault_stop}}")
        t = t_next
        i += 1
    out.append("resets: [" + ", ".join(f"{r:.3f}" for r in resets) + "]")
    if faults:
        out.append("faults:")
        out += faults
    out.append("expect:")
    out += ["  - {kind: no_moving_contact}", "  - {kind: separation_kept}",
            "  - {kind: stops_when_too_close}"]
    out += expects
    return "\n".join(out) + "\n", len(faults)


def rss_kib(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def audit_check(log_path, faults, name):
    """The audit log of a segment (docs/formats.md): whole lines of JSON, start first and stop
    last, the modes chained (each change from the one before), one fault event per injected
    fault (plus start-up's, from none: every fault latches and every reset is taken, so none
    other), one reset event per reset (the start interlock's and each fault's), each from the
    scenario's operator, taken (out of
    fault_stop). Faults that start while another is latched are recorded too (not counted)."""
    r = {"audit_ok": False}
    try:
        with open(log_path, "rb") as f:
            text = f.read().decode()
    except OSError as e:
        r["audit_error"] = str(e)
        return r
    if not text.endswith("\n"):
        r["audit_error"] = "the log ends in a cut line"
        return r
    try:
        ev = [json.loads(line) for line in text.splitlines()]
    except ValueError as e:
        r["audit_error"] = f"a line is not JSON: {e}"
        return r
    mode, chained = "none", True
    for e in ev:
        if e["event"] in ("mode", "fault"):
            # a fault may start while another is latched (no change of mode)
            chained = chained and e["from"] == mode and (e["event"] == "fault" or
                                                         e["to"] != mode)
            mode = e["to"]
    # Into fault_stop from another mode: once per injected fault (a fault whose input flickers
    # may add faults from fault_stop, which are recorded but not counted here).
    fault_events = [e for e in ev if e["event"] == "fault" and
                    e["from"] not in ("none", "fault_stop")]
    resets = [e for e in ev if e["event"] == "reset"]
    operator = f"cobot-guard scenario '{name}': operator"
    r.update({
        "audit_events": len(ev), "audit_faults": len(fault_events), "audit_resets": len(resets),
        "audit_chained": chained,
        "audit_ok": (bool(ev) and ev[0]["event"] == "start" and ev[-1]["event"] == "stop" and
                     chained and len(fault_events) == faults and len(resets) == faults + 1 and
                     all(e["writer_user_data"] == operator and e["mode_before"] == "fault_stop"
                         and e["mode_after"] != "fault_stop" for e in resets)),
    })
    return r


def run_segment(path, domain, sample_s, rss_growth_kib, faults):
    log_path = path[:-len(".yaml")] + ".audit.jsonl"
    for old in glob.glob(log_path + "*"):  # the log, its rotated files and its lock
        os.remove(old)
    serve = subprocess.Popen([CLI, "serve", "--config",
                              os.path.join(ROOT, "config", "cells", "default.yaml"),
                              "--sim-time", "--domain", str(domain), "--audit-log", log_path],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    time.sleep(1.0)
    start = time.monotonic()
    replay = subprocess.Popen([CLI, "replay", path, "--json", "--domain", str(domain)],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    samples = []
    while replay.poll() is None:
        r = rss_kib(serve.pid)
        if r is not None:
            samples.append((time.monotonic() - start, r))
        time.sleep(sample_s)
    out, err = replay.communicate()
    serve_alive = serve.poll() is None
    serve.terminate()
    try:
        _, serve_err = serve.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        serve.kill()
        _, serve_err = serve.communicate()
    result = {"file": path, "wall_s": round(time.monotonic() - start, 1),
              "replay_exit": replay.returncode, "serve_alive": serve_alive}
    summary = None
    for line in out.splitlines():
        if line.startswith("{"):
            summary = json.loads(line)
    if summary:
        result["passed"] = summary.get("passed")
        result["failed"] = [e for e in summary.get("expectations", []) if not e.get("passed")]
        result["contacts"] = len(summary.get("contacts", []))
        result["mean_speed_scaling"] = summary.get("mean_speed_scaling")
        result["max_cycle_latency_ms"] = summary.get("max_cycle_latency_ms")
    else:
        result["passed"] = False
        result["error"] = (err or "")[-2000:]
    if len(samples) >= 8:
        # After the warm-up quarter: the growth from its first tenth's least to the peak, and
        # the least-squares slope of VmRSS over wall time (a leak's rate).
        quarter = samples[len(samples) // 4:]
        base = min(r for _, r in quarter[: max(1, len(quarter) // 10)])
        peak = max(r for _, r in quarter)
        n = len(quarter)
        mt = sum(t for t, _ in quarter) / n
        mr = sum(r for _, r in quarter) / n
        var = sum((t - mt) ** 2 for t, _ in quarter)
        slope = sum((t - mt) * (r - mr) for t, r in quarter) / var if var > 0 else 0.0
        result["rss_kib_after_warmup"] = base
        result["rss_kib_peak"] = peak
        result["rss_growth_kib"] = peak - base
        result["rss_slope_kib_per_min"] = round(60.0 * slope, 2)
        result["rss_ok"] = peak - base <= rss_growth_kib
    else:
        result["rss_ok"] = False
    name = os.path.basename(path)[:-len(".yaml")]
    result.update(audit_check(log_path, faults, name))
    result["ok"] = (bool(result["passed"]) and replay.returncode == 0 and serve_alive and
                    result["rss_ok"] and result["audit_ok"])
    if not result["ok"] and serve_err:
        result["serve_stderr"] = serve_err[-2000:]
    return result


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--minutes", type=float, default=60.0, help="simulated minutes in all")
    ap.add_argument("--segment-s", type=float, default=600.0, help="simulated seconds per segment")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--people", type=int, default=2)
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "soak"))
    ap.add_argument("--domain", type=int, default=97)
    ap.add_argument("--rss-sample-s", type=float, default=2.0)
    ap.add_argument("--rss-growth-kib", type=int, default=2048,
                    help="largest growth of serve's VmRSS after the warm-up quarter")
    ap.add_argument("--generate-only", action="store_true")
    a = ap.parse_args()
    if not (0 < a.segment_s <= 600):
        sys.exit("soak: --segment-s must be in (0, 600] (a scenario's duration_s)")
    os.makedirs(a.out, exist_ok=True)
    total = a.minutes * 60.0
    n = max(1, math.ceil(total / a.segment_s - 1e-9))
    ok = True
    for k in range(n):
        seed = a.seed + k
        dur = min(a.segment_s, total - k * a.segment_s)
        text, nfaults = scenario(seed, dur, a.people)
        path = os.path.join(a.out, f"soak_{seed}.yaml")
        with open(path, "w") as f:
            f.write(text)
        print(f"soak: segment {k + 1}/{n}: {path} ({dur:.0f} s, {nfaults} faults)", flush=True)
        if a.generate_only:
            continue
        r = run_segment(path, a.domain, a.rss_sample_s, a.rss_growth_kib, nfaults)
        print(json.dumps(r), flush=True)
        ok = ok and r["ok"]
    print("soak: " + ("PASS" if ok else "FAIL"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
