//! Our `makespan` search skips a start that could have happened at an earlier moment
//! (its agents idle and its inputs unused since then). These instances need starts that
//! look late but are not: the helper of a hand-over, or an input, becomes free just then.

use tandem::planner::{Instance, Objective, Options, solve};

use super::exhaustive::Brute;

/// Both searches find the exhaustive optimum with a valid plan; returns it.
fn makespan(instance: &Instance) -> f64 {
    let problem = instance.validate().expect("valid");
    let expected = Brute::new(instance).best(Objective::Makespan);
    for baseline in [false, true] {
        let options = Options {
            baseline,
            ..Options::default()
        };
        let outcome = solve(&problem, Objective::Makespan, options);
        assert!(outcome.optimal, "baseline {baseline}");
        assert_eq!(outcome.cost, Some(expected), "baseline {baseline}");
        assert_eq!(outcome.plan.check(&problem, Objective::Makespan), Ok(()));
    }
    expected
}

/// h, idle from 0, can only do X with a hand-over; r, its only helper, is released at 5.
#[test]
fn a_start_waits_for_its_helper_to_become_free() {
    let instance = Instance::from_json(
        r#"{"agents": ["h", "r"], "release": {"r": 5},
            "nodes": [{"id": "P", "parts": ["P"]}, {"id": "Q", "parts": ["Q"]},
                      {"id": "X", "parts": ["P", "Q"]}],
            "root": "X",
            "actions": [{"id": "x", "output": "X", "inputs": ["P", "Q"],
                         "cost": {"h": 2, "r": null}, "handover": {"h": 1}}]}"#,
    )
    .expect("parses");
    assert_eq!(makespan(&instance), 8.0);
}

/// h could start A at 0 but is slow at it; r does A by 2, and h, idle since 0, does B
/// the moment A is there.
#[test]
fn an_idle_agent_starts_when_an_input_arrives() {
    let instance = Instance::from_json(
        r#"{"agents": ["h", "r"],
            "nodes": [{"id": "P", "parts": ["P"]}, {"id": "Q", "parts": ["Q"]},
                      {"id": "S", "parts": ["S"]}, {"id": "A", "parts": ["P", "Q"]},
                      {"id": "B", "parts": ["P", "Q", "S"]}],
            "root": "B",
            "actions": [
              {"id": "a", "output": "A", "inputs": ["P", "Q"], "cost": {"h": 20, "r": 2}},
              {"id": "b", "output": "B", "inputs": ["A", "S"], "cost": {"h": 1, "r": 20}}]}"#,
    )
    .expect("parses");
    assert_eq!(makespan(&instance), 3.0);
}
