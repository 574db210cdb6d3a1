//! The team-level planner, from the outside: on random small instances of every family and
//! objective its cost equals an exhaustive search written here independently, its plans are
//! valid and cost what they say; bad instances are refused naming the culprit; and the
//! `tandem plan` command line behaves as issue 6 describes.

#[path = "planner/cli.rs"]
mod cli;
#[path = "planner/exhaustive.rs"]
mod exhaustive;
#[path = "planner/validation.rs"]
mod validation;

use exhaustive::{Brute, roughen, shared_instance};
use proptest::prelude::*;
use tandem::planner::generate::{Family, generate};
use tandem::planner::{Instance, Objective, Options, solve};

fn assert_planner_matches_brute_force(instance: &Instance) -> Result<(), TestCaseError> {
    // Random gaps may leave no finite way to the root; such instances are refused.
    let Ok(problem) = instance.validate() else {
        return Ok(());
    };
    let brute = Brute::new(instance);
    for objective in Objective::ALL {
        let expected = brute.best(objective);
        for baseline in [false, true] {
            let outcome = solve(
                &problem,
                objective,
                Options {
                    baseline,
                    timeout: None,
                },
            );
            prop_assert!(outcome.optimal);
            let cost = outcome.cost.unwrap_or(f64::NAN);
            prop_assert_eq!(
                cost,
                expected,
                "{} (baseline {}) on {}",
                objective,
                baseline,
                instance.to_json()
            );
            prop_assert_eq!(outcome.plan.check(&problem, objective), Ok(()));
            prop_assert_eq!(outcome.plan.cost(objective), cost);
        }
    }
    Ok(())
}

fn small_family() -> impl Strategy<Value = (Family, usize, usize)> {
    prop_oneof![
        (3usize..=5, 1usize..=3).prop_map(|(n, k)| (Family::StronglyConnected, n, k)),
        (prop_oneof![Just(2usize), Just(4)], 1usize..=3).prop_map(|(n, k)| (Family::Binary, n, k)),
        (3usize..=5, 1usize..=3).prop_map(|(n, k)| (Family::Chain, n, k)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn the_planner_finds_the_exhaustive_optimum_with_a_valid_plan_on_every_family(
        (family, parts, agents) in small_family(), seed in any::<u64>(), rough in any::<u64>(), plain in any::<bool>(),
    ) {
        let instance = generate(family, parts, agents, seed).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let instance = if plain { instance } else { roughen(instance, rough) };
        assert_planner_matches_brute_force(&instance)?;
    }

    #[test]
    fn a_subassembly_feeding_two_actions_is_built_once_and_the_optimum_is_found(
        seed in any::<u64>(), agents in 1usize..=3, rough in any::<u64>(),
    ) {
        assert_planner_matches_brute_force(&roughen(shared_instance(seed, agents), rough))?;
    }
}

#[test]
fn binary_eight_parts_with_three_agents_matches_the_exhaustive_optimum() {
    for seed in 1..=2 {
        let instance = generate(Family::Binary, 8, 3, seed).expect("generated");
        assert_planner_matches_brute_force(&instance).expect("matches");
    }
}

/// The root needs X, T and S; T needs U, which needs S: S must come well before T.
fn deep_shared_instance(seed: u64) -> Instance {
    let mut rng = tandem::planner::generate::SplitMix64::new(seed);
    let mut cost = || {
        let mut c = || rng.between(1, 20);
        format!(r#"{{"w1": {}, "w2": {}}}"#, c(), c())
    };
    let action = |id: &str, output: &str, inputs: &str, cost: String| {
        format!(r#"{{"id": "{id}", "output": "{output}", "inputs": [{inputs}], "cost": {cost}}}"#)
    };
    let actions = [
        action("s", "S", r#""A", "B""#, cost()),
        action("u", "U", r#""S", "D""#, cost()),
        action("t", "T", r#""U", "C""#, cost()),
        action("x", "X", r#""E", "F""#, cost()),
        action("r", "R", r#""X", "T", "S""#, cost()),
    ];
    let node = |id: &str, parts: &str| format!(r#"{{"id": "{id}", "parts": [{parts}]}}"#);
    let nodes = [
        node("A", r#""A""#),
        node("B", r#""B""#),
        node("C", r#""C""#),
        node("D", r#""D""#),
        node("E", r#""E""#),
        node("F", r#""F""#),
        node("S", r#""A", "B""#),
        node("U", r#""A", "B", "D""#),
        node("T", r#""A", "B", "C", "D""#),
        node("X", r#""E", "F""#),
        node("R", r#""A", "B", "C", "D", "E", "F", "R""#),
    ];
    let json = format!(
        r#"{{"agents": ["w1", "w2"], "nodes": [{}], "root": "R", "actions": [{}]}}"#,
        nodes.join(", "),
        actions.join(", ")
    );
    Instance::from_json(&json).expect("parses")
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Caught the maximal-step rule skipping a needed step, and the packing bound counting
    /// a shared action twice, on a graph that is not tree-like.
    #[test]
    fn a_subassembly_needed_deep_below_another_pending_one_is_still_planned(seed in any::<u64>()) {
        assert_planner_matches_brute_force(&deep_shared_instance(seed))?;
    }
}

/// The root needs S and T, and T needs S too: S must be built before T, never beside it.
#[test]
fn a_subassembly_needed_both_by_the_root_and_by_another_input_is_built_first() {
    let instance = Instance::from_json(
        r#"{"agents": ["w1", "w2"],
            "nodes": [{"id": "A", "parts": ["A"]}, {"id": "B", "parts": ["B"]},
                      {"id": "C", "parts": ["C"]}, {"id": "S", "parts": ["A", "B"]},
                      {"id": "T", "parts": ["A", "B", "C"]}, {"id": "R", "parts": ["A", "B", "C", "R"]}],
            "root": "R",
            "actions": [
              {"id": "s", "output": "S", "inputs": ["A", "B"], "cost": {"w1": 9, "w2": 1}},
              {"id": "t", "output": "T", "inputs": ["S", "C"], "cost": {"w1": 5, "w2": 9}},
              {"id": "r", "output": "R", "inputs": ["T", "S"], "cost": {"w1": 2, "w2": 2}}]}"#,
    )
    .expect("parses");
    assert_planner_matches_brute_force(&instance).expect("matches the exhaustive search");
    let problem = instance.validate().expect("valid");
    let outcome = solve(&problem, Objective::StepMax, Options::default());
    assert_eq!(outcome.cost, Some(8.0), "s, then t, then r, one step each");
}
