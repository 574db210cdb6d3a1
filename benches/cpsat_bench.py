"""Our planner against OR-Tools CP-SAT on the same `makespan` instances, side by side
(benches/README.md; run through `benches/cpsat.sh`, which sets up OR-Tools). For each
case and seed it writes the instance with `tandem plan generate`, times a whole
`tandem plan FILE --objective makespan --timeout T` process, then CP-SAT with as many
workers and the same timeout, and prints a markdown table: both times, both costs,
whether each proved its plan optimal, CP-SAT's bound, and CP-SAT's time over ours.
"""

import json
import os
import subprocess
import sys
import tempfile
import time

from cpsat_makespan import solve

CASES = [
    ("binary", 32, 2),
    ("binary", 64, 3),
    ("chain", 20, 3),
    ("strongly-connected", 8, 3),
    ("strongly-connected", 10, 2),
]


def main():
    tandem, seeds, timeout, workers = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])
    only = sys.argv[5] if len(sys.argv) > 5 else None
    print(f"CP-SAT {workers} workers, timeout {timeout:g} s for both; times in ms\n")
    print("| family | parts | agents | seed | ours ms | ours cost | ours proved | CP-SAT ms | CP-SAT cost | CP-SAT proved | CP-SAT bound | CP-SAT / ours |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as scratch:
        for family, parts, agents in CASES:
            if only and family != only:
                continue
            for seed in range(1, seeds + 1):
                path = os.path.join(scratch, f"{family}-{parts}-{agents}-{seed}.json")
                with open(path, "w") as f:
                    subprocess.run(
                        [tandem, "plan", "generate", "--family", family, "--parts", str(parts),
                         "--agents", str(agents), "--seed", str(seed)],
                        stdout=f, check=True)
                began = time.perf_counter()
                run = subprocess.run(
                    [tandem, "plan", path, "--objective", "makespan", "--timeout", str(timeout)],
                    capture_output=True, text=True)
                ours_ms = (time.perf_counter() - began) * 1e3
                ours = json.loads(run.stdout)
                with open(path) as f:
                    theirs = solve(json.load(f), timeout, workers)
                cost = lambda c: "-" if c is None else f"{c:g}"
                print(f"| {family} | {parts} | {agents} | {seed} | {ours_ms:.0f} | {cost(ours['cost'])} | "
                      f"{'yes' if ours['optimal'] else 'no'} | {theirs['millis']:.0f} | {cost(theirs['cost'])} | "
                      f"{'yes' if theirs['optimal'] else 'no'} | {theirs['bound']:g} | "
                      f"{theirs['millis'] / max(ours_ms, 1e-3):.1f}x |", flush=True)


if __name__ == "__main__":
    main()
