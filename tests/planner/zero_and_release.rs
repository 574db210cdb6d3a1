//! Actions of cost 0 and release times under `makespan`, as the cell makes them: a running
//! task is an action of cost 0 whose agent is released when the task ends, and a
//! "finish" action of cost 0 joins the final tasks. The makespan is the time the root is
//! finished (docs/planner.md, the model): the release of an agent that does nothing is no cost.

use tandem::planner::astar::Space;
use tandem::planner::bounds::{Bounds, Guide};
use tandem::planner::makespan::TimeSpace;
use tandem::planner::{Instance, Objective, Options, solve};

/// start -> A -> B (the root); only `h` can do either. Listed B first when `b_first`, so
/// the plan's entries for `h` at one instant come in both orders.
fn chain(a_cost: f64, release: &str, b_first: bool) -> Instance {
    chain_of(a_cost, release, b_first, r#""B", "start""#)
}

/// [`chain`] with B's parts given: with A's among them the problem is tree-like.
fn chain_of(a_cost: f64, release: &str, b_first: bool, b_parts: &str) -> Instance {
    let a = format!(
        r#"{{"id": "A", "output": "A", "inputs": ["start"], "cost": {{"h": {a_cost}, "r": null}}}}"#
    );
    let b = r#"{"id": "B", "output": "B", "inputs": ["A"], "cost": {"h": 5, "r": null}}"#;
    let actions = if b_first {
        format!("{b}, {a}")
    } else {
        format!("{a}, {b}")
    };
    Instance::from_json(&format!(
        r#"{{"agents": ["h", "r"],
            "nodes": [{{"id": "start", "parts": ["start"]}},
                      {{"id": "A", "parts": ["A", "start"]}},
                      {{"id": "B", "parts": [{b_parts}]}}],
            "root": "B", "release": {release}, "actions": [{actions}]}}"#
    ))
    .expect("parses")
}

/// Solves with ours and the baseline; checks the plan and that it costs what is reported.
fn makespan(instance: &Instance) -> f64 {
    let problem = instance.validate().expect("valid");
    let mut costs = Vec::new();
    for baseline in [false, true] {
        let options = Options {
            baseline,
            ..Options::default()
        };
        let outcome = solve(&problem, Objective::Makespan, options);
        assert!(outcome.optimal, "baseline {baseline}");
        let cost = outcome.cost.expect("a plan");
        assert_eq!(outcome.plan.check(&problem, Objective::Makespan), Ok(()));
        assert_eq!(outcome.plan.cost(Objective::Makespan), cost);
        costs.push(cost);
    }
    assert_eq!(costs[0], costs[1], "ours and the baseline agree");
    costs[0]
}

#[test]
fn an_action_of_cost_zero_finishes_when_it_starts() {
    for b_first in [false, true] {
        assert_eq!(makespan(&chain(0.0, "{}", b_first)), 5.0);
        // h is released at 2, does A at 2 (no time) and B from 2 to 7.
        assert_eq!(makespan(&chain(0.0, r#"{"h": 2}"#, b_first)), 7.0);
    }
}

#[test]
fn actions_of_cost_zero_are_fine_under_every_objective() {
    for b_first in [false, true] {
        let problem = chain(0.0, "{}", b_first).validate().expect("valid");
        for objective in Objective::ALL {
            let outcome = solve(&problem, objective, Options::default());
            assert_eq!(outcome.cost, Some(5.0), "{objective}");
            assert_eq!(
                outcome.plan.check(&problem, objective),
                Ok(()),
                "{objective}"
            );
        }
    }
}

#[test]
fn the_release_of_an_agent_that_does_nothing_costs_nothing() {
    for b_first in [false, true] {
        assert_eq!(makespan(&chain(3.0, r#"{"r": 2}"#, b_first)), 8.0);
        assert_eq!(makespan(&chain(0.0, r#"{"r": 2}"#, b_first)), 5.0);
        assert_eq!(makespan(&chain(3.0, r#"{"r": 20}"#, b_first)), 8.0);
        assert_eq!(makespan(&chain(0.0, r#"{"r": 20}"#, b_first)), 5.0);
        assert_eq!(makespan(&chain(3.0, r#"{"h": 1, "r": 50}"#, b_first)), 9.0);
    }
}

/// Two final tasks X (h, 4 s) and Y (r, 6 s, released at 1) joined by a finish of cost 0.
#[test]
fn a_finish_action_of_cost_zero_joins_the_final_tasks() {
    let instance = Instance::from_json(
        r#"{"agents": ["h", "r"],
            "nodes": [{"id": "start", "parts": ["start"]},
                      {"id": "X", "parts": ["X", "start"]},
                      {"id": "Y", "parts": ["Y", "start"]},
                      {"id": "finished", "parts": ["finished", "start"]}],
            "root": "finished", "release": {"r": 1},
            "actions": [
              {"id": "finished#all", "output": "finished", "inputs": ["X", "Y"],
               "cost": {"h": 0, "r": 0}},
              {"id": "X", "output": "X", "inputs": ["start"], "cost": {"h": 4, "r": null}},
              {"id": "Y", "output": "Y", "inputs": ["start"], "cost": {"h": null, "r": 6}}]}"#,
    )
    .expect("parses");
    assert_eq!(makespan(&instance), 7.0);
}

/// The capacity bound (agents' time up to the end holds the work left) once counted an
/// idle agent's release as busy time: (8 + 0 + 20) / 2 = 14 for a plan of 8. It must
/// never exceed the optimum.
#[test]
fn the_capacity_bound_gives_an_idle_agent_released_late_no_busy_time() {
    for (a_cost, release, optimum) in [(3.0, r#"{"r": 20}"#, 8.0), (0.0, r#"{"r": 20}"#, 5.0)] {
        let tree = chain_of(a_cost, release, false, r#""A", "B", "start""#);
        assert_eq!(makespan(&tree), optimum);
        let problem = tree.validate().expect("valid");
        assert!(
            problem.tree_like,
            "the capacity bound applies to tree-like problems"
        );
        let table = Bounds::new(&problem);
        let space = TimeSpace::new(&problem, &table, Guide::Ours);
        let bound = space.bound(&space.start(), f64::INFINITY).value();
        assert!(
            bound <= optimum,
            "bound {bound} above the optimum {optimum}"
        );
        assert_eq!(bound, optimum, "here the bound is exact");
    }
}

#[test]
fn a_root_of_one_part_is_built_already_at_no_cost_under_every_objective() {
    let instance = Instance::from_json(
        r#"{"agents": ["r", "h"], "nodes": [{"id": "A", "parts": ["A"]}], "root": "A", "actions": []}"#,
    )
    .expect("JSON");
    let problem = instance.validate().expect("valid");
    for objective in [Objective::StepMax, Objective::Makespan, Objective::Total] {
        for baseline in [false, true] {
            let outcome = solve(
                &problem,
                objective,
                Options {
                    baseline,
                    ..Options::default()
                },
            );
            assert_eq!(
                outcome.cost.map(f64::to_bits),
                Some(0f64.to_bits()),
                "{objective:?}: {:?}",
                outcome.cost
            );
            assert!(outcome.optimal && outcome.plan.entries.is_empty());
        }
    }
}
