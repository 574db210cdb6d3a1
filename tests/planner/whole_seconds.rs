//! When every cost, hand-over and release is a whole number of seconds, so is every plan's
//! cost and every cost still to pay, and our bounds round up; otherwise they must not.

use tandem::planner::astar::Space;
use tandem::planner::bounds::{Bounds, Guide};
use tandem::planner::makespan::TimeSpace;
use tandem::planner::steps::StepSpace;
use tandem::planner::{Instance, Objective, Options, solve};

/// Three independent pairs X, Y, Z joined by a root of cost `root`; w1 and w2 each take
/// 1 s for every pair, so the pairs' work (3 s) spread over two agents gives 1.5 s.
fn three_pairs(root: f64) -> Instance {
    let pair = |id: &str| {
        format!(
            r#"{{"id": "{}", "output": "{id}", "inputs": ["{id}1", "{id}2"], "cost": {{"w1": 1, "w2": 1}}}}"#,
            id.to_lowercase()
        )
    };
    let nodes: Vec<String> = ["X", "Y", "Z"]
        .iter()
        .flat_map(|id| {
            [
                format!(r#"{{"id": "{id}1", "parts": ["{id}1"]}}"#),
                format!(r#"{{"id": "{id}2", "parts": ["{id}2"]}}"#),
                format!(r#"{{"id": "{id}", "parts": ["{id}1", "{id}2"]}}"#),
            ]
        })
        .collect();
    Instance::from_json(&format!(
        r#"{{"agents": ["w1", "w2"],
            "nodes": [{}, {{"id": "R", "parts": ["X1", "X2", "Y1", "Y2", "Z1", "Z2"]}}],
            "root": "R",
            "actions": [{}, {}, {},
              {{"id": "r", "output": "R", "inputs": ["X", "Y", "Z"], "cost": {{"w1": {root}, "w2": {root}}}}}]}}"#,
        nodes.join(", "),
        pair("X"),
        pair("Y"),
        pair("Z")
    ))
    .expect("parses")
}

fn start_bounds(instance: &Instance) -> (f64, f64) {
    let problem = instance.validate().expect("valid");
    let table = Bounds::new(&problem);
    let time = TimeSpace::new(&problem, &table, Guide::Ours);
    let steps = StepSpace::new(&problem, &table, Objective::StepMax, Guide::Ours);
    (
        time.bound(&time.start(), f64::INFINITY).value(),
        steps.quick_bound(&steps.start()),
    )
}

fn optimum(instance: &Instance, objective: Objective) -> Option<f64> {
    let problem = instance.validate().expect("valid");
    solve(&problem, objective, Options::default()).cost
}

#[test]
fn whole_seconds_round_the_bounds_up() {
    let instance = three_pairs(1.0);
    // Makespan: the root after the pairs' work spread over both agents, 1 + 1.5 s,
    // rounds up to the optimum. Step-max: the root's step after two steps of pairs.
    assert_eq!(start_bounds(&instance), (3.0, 3.0));
    assert_eq!(optimum(&instance, Objective::Makespan), Some(3.0));
    assert_eq!(optimum(&instance, Objective::StepMax), Some(3.0));
}

#[test]
fn a_fraction_of_a_second_anywhere_keeps_the_bounds_as_they_are() {
    let instance = three_pairs(0.5);
    // Makespan: 0.5 after the pairs' spread work (1.5 s), not rounded up to 3.
    assert_eq!(start_bounds(&instance), (2.0, 2.5));
    assert_eq!(optimum(&instance, Objective::Makespan), Some(2.5));
    assert_eq!(optimum(&instance, Objective::StepMax), Some(2.5));
}
