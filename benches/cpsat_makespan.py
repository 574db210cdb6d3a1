"""Solves a planning instance (docs/planner.md, the instance file) for `makespan` with
OR-Tools CP-SAT, the comparison for `benches/cpsat.sh`. Run alone, prints one line of
JSON: {"cost": ..., "optimal": ..., "bound": ..., "millis": ..., "build_millis": ...}
(`millis` is building the model and solving it; `build_millis` the building alone).

The model: a Boolean per action (used or not) and an optional interval per action and
able agent; the root is built once, every used action's inputs are built once (parts of
a tree-like instance are never used twice, so a subassembly feeds at most one used
action), each agent's intervals do not overlap, an action starts after its inputs'
producers end and after its agent's release. Hand-overs are not modelled (the
benchmark families have none): such an instance is refused.
"""

import json
import sys
import time

from ortools.sat.python import cp_model


def solve(instance, timeout, workers):
    agents = instance["agents"]
    release = instance.get("release", {})
    nodes = {n["id"]: n for n in instance["nodes"]}
    atomic = {v for v, n in nodes.items() if len(set(n["parts"])) == 1}
    actions = instance["actions"]
    if any(a.get("handover") for a in actions):
        sys.exit("cpsat_makespan.py: hand-overs are not modelled")
    if any(c is not None and c != int(c) for a in actions for c in a["cost"].values()):
        sys.exit("cpsat_makespan.py: only whole seconds are modelled")
    began = time.perf_counter()
    horizon = 0
    for a in actions:
        costs = [c for c in a["cost"].values() if c is not None]
        if costs:
            horizon += int(max(costs))
    horizon += int(max(release.values(), default=0))
    model = cp_model.CpModel()
    used, start, end = {}, {}, {}
    per_agent = {w: [] for w in agents}
    producers = {v: [] for v in nodes}
    consumers = {v: [] for v in nodes}
    for a in actions:
        able = [(w, c) for w, c in a["cost"].items() if c is not None]
        if not able:
            continue
        i = a["id"]
        used[i] = model.new_bool_var(f"used_{i}")
        start[i] = model.new_int_var(0, horizon, f"start_{i}")
        end[i] = model.new_int_var(0, horizon, f"end_{i}")
        choices = []
        for w, c in able:
            on = model.new_bool_var(f"on_{i}_{w}")
            interval = model.new_optional_fixed_size_interval_var(
                start[i], int(c), on, f"at_{i}_{w}"
            )
            model.add(end[i] == start[i] + int(c)).only_enforce_if(on)
            model.add(start[i] >= int(release.get(w, 0))).only_enforce_if(on)
            per_agent[w].append(interval)
            choices.append(on)
        model.add(sum(choices) == used[i])
        producers[a["output"]].append(i)
        for u in a["inputs"]:
            consumers[u].append(i)
    ready = {v: model.new_int_var(0, horizon, f"ready_{v}") for v in nodes if v not in atomic}
    for a in actions:
        i = a["id"]
        if i not in used:
            continue
        model.add(ready[a["output"]] >= end[i]).only_enforce_if(used[i])
        for u in a["inputs"]:
            if u in atomic:
                continue
            model.add(start[i] >= ready[u]).only_enforce_if(used[i])
    root = instance["root"]
    for v in nodes:
        if v in atomic:
            continue
        built = sum(used[p] for p in producers[v])
        if v == root:
            model.add(built == 1)
        else:
            needed = sum(used[c] for c in consumers[v])
            model.add(built == needed)
            model.add(needed <= 1)
    for w in agents:
        model.add_no_overlap(per_agent[w])
    makespan = model.new_int_var(0, horizon, "makespan")
    model.add(makespan == ready[root])
    model.minimize(makespan)
    solver = cp_model.CpSolver()
    solver.parameters.max_time_in_seconds = timeout
    solver.parameters.num_workers = workers
    built = time.perf_counter()
    status = solver.solve(model)
    done = time.perf_counter()
    found = status in (cp_model.OPTIMAL, cp_model.FEASIBLE)
    return {
        "cost": solver.objective_value if found else None,
        "optimal": status == cp_model.OPTIMAL,
        "bound": solver.best_objective_bound,
        "millis": round((done - began) * 1e3, 1),
        "build_millis": round((built - began) * 1e3, 1),
    }


def main():
    if len(sys.argv) < 2:
        sys.exit("usage: cpsat_makespan.py INSTANCE.json [TIMEOUT_SECONDS] [WORKERS]")
    with open(sys.argv[1]) as f:
        instance = json.load(f)
    timeout = float(sys.argv[2]) if len(sys.argv) > 2 else 60.0
    workers = int(sys.argv[3]) if len(sys.argv) > 3 else 2
    print(json.dumps(solve(instance, timeout, workers)))


if __name__ == "__main__":
    main()
