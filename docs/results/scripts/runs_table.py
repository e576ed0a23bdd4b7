#!/usr/bin/env python3
"""Print the runs of a sweep (its sweep.json) as a Markdown table, with the CPU time in all.

Usage: runs_table.py SWEEP.json

One row per run: study, variation (and replica), status, steps, simulated time, CPU seconds
and its starts; a variation that shares another's run says which. The CPU seconds are the
sweep's record: wall seconds times threads, summed over every start of the run (a start given
up and begun again fresh counts too).
"""
import json
import sys


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        sweep = json.load(f)
    print("| study | variation | status | steps | t [ms] | CPU [s] | starts |")
    print("|---|---|---|---|---|---|---|")
    cpu = 0.0
    runs = 0
    for v in sweep["variations"]:
        name = v["variation"] + (f" (replica {v['replica']})" if "replica" in v else "")
        if v.get("same_as"):
            print(f"| {v['study']} | {name} | {v['status']} (the run of {v['same_as']}) | | | | |")
            continue
        t = f"{v['t'] * 1e3:.3f}" if "t" in v else ""
        print(f"| {v['study']} | {name} | {v['status']} | {v.get('steps', '')} | {t} | "
              f"{v.get('cpu_seconds', 0):.0f} | {', '.join(v.get('starts', []))} |")
        if v["status"] == "complete":
            cpu += v.get("cpu_seconds", 0)
            runs += 1
    print()
    print(f"{runs} complete runs, {cpu / 3600:.2f} CPU hours as recorded.")


if __name__ == "__main__":
    main()
