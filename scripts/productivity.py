#!/usr/bin/env python3
"""Task time of every bundled scenario under each way of counting unseen space (issue 15).

Runs each scenarios/*.yaml with `cobot-guard run --direct --json` three times, its cell's
`perception.occluded_space` set to `free`, `occupied_behind_people` (occlusion_depth_m 0.4) and
`possibly_occupied` (every wall open, the floor and the top not; 30 litres; 0.03 m), and prints
one markdown table: task time (or "unfinished"), mean scale, whether the scenario's own
expectations held. The edited cells are written next to the originals (so that their relative
paths resolve) under a name starting with `.productivity_` and removed afterwards.

Usage: scripts/productivity.py [BINARY] [SCENARIO...]   (default build/src/app/cobot-guard,
every bundled scenario)
"""
import json
import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
MODES = {
    "free": "  occluded_space: free\n",
    "occupied_behind_people": "  occluded_space: occupied_behind_people\n  occlusion_depth_m: 0.4\n",
    "possibly_occupied": "  occluded_space: possibly_occupied\n"
    "  unseen: {open_faces: [x_min, x_max, y_min, y_max], min_person_volume_m3: 0.03, "
    "depth_margin_m: 0.03}\n",
}


def edited_cell(cell: pathlib.Path, mode: str) -> pathlib.Path:
    text = cell.read_text()
    new, n = re.subn(r"^  occluded_space: .*\n", MODES[mode], text, count=1, flags=re.M)
    if n != 1:
        raise SystemExit(f"productivity: {cell}: no perception.occluded_space line to replace")
    out = cell.with_name(f".productivity_{mode}_{cell.name}")
    out.write_text(new)
    return out


def main() -> int:
    args = sys.argv[1:]
    binary = ROOT / "build/src/app/cobot-guard"
    if args and not args[0].endswith(".yaml"):
        binary = pathlib.Path(args.pop(0))
    scenarios = [pathlib.Path(a) for a in args] or sorted((ROOT / "scenarios").glob("*.yaml"))
    made = []
    rows = []
    try:
        for sc in scenarios:
            text = sc.read_text()
            m = re.search(r"^cell: (.*)$", text, flags=re.M)
            if not m:
                raise SystemExit(f"productivity: {sc}: no cell")
            cell = (sc.parent / m.group(1).strip()).resolve()
            row = [sc.stem]
            for mode in MODES:
                ec = edited_cell(cell, mode)
                made.append(ec)
                es = sc.with_name(f".productivity_{mode}_{sc.name}")
                es.write_text(text.replace(m.group(0), f"cell: {ec}", 1))
                made.append(es)
                r = subprocess.run([str(binary), "run", str(es), "--direct", "--json"],
                                   capture_output=True, text=True)
                try:
                    j = json.loads(r.stdout)
                except json.JSONDecodeError:
                    row.append(f"error ({r.stderr.strip().splitlines()[-1:]})")
                    continue
                task = j.get("task_time_s")
                nominal = j.get("nominal_task_time_s")
                t = "unfinished" if task is None else f"{task:.2f} s"
                row.append(f"{t} / {j['mean_speed_scaling']:.2f} / {'ok' if j['passed'] else 'fails'}"
                           + (f" (nominal {nominal:.2f} s)" if mode == "free" and nominal else ""))
            rows.append(row)
            print(" | ".join(row), file=sys.stderr, flush=True)
    finally:
        for f in made:
            f.unlink(missing_ok=True)
    print("| scenario | " + " | ".join(MODES) + " |")
    print("|---|" + "---|" * len(MODES))
    for row in rows:
        print("| " + " | ".join(row) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
