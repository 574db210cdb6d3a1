//! The per-agent packing bound (`bounds::Bounds::packing`) on flat instances: n pairs of
//! parts, each joined by one action, then a root joining all the pairs. The pairs'
//! actions are independent, so the best `step-max` plan does them in steps, best packed,
//! and then the root alone: the bound on the pairs plus the root's least duration is the
//! optimum exactly, and never above it once hand-overs and gaps are added.

use std::collections::BTreeMap;

use proptest::prelude::*;
use tandem::planner::bounds::Bounds;
use tandem::planner::generate::SplitMix64;
use tandem::planner::instance::{ActionSpec, NodeSpec};
use tandem::planner::{Instance, Objective};

use super::exhaustive::{Brute, roughen};

fn flat_instance(seed: u64, pairs: usize, agents: usize) -> Instance {
    let mut rng = SplitMix64::new(seed);
    let names: Vec<String> = (1..=agents).map(|k| format!("w{k}")).collect();
    let mut cost = || {
        names
            .iter()
            .map(|w| (w.clone(), Some(rng.between(1, 20) as f64)))
            .collect()
    };
    let node = |id: String, parts: Vec<String>| NodeSpec { id, parts };
    let mut nodes = Vec::new();
    let mut actions = Vec::new();
    let mut all_parts = Vec::new();
    for i in 0..pairs {
        let (a, b) = (format!("a{i}"), format!("b{i}"));
        nodes.push(node(a.clone(), vec![a.clone()]));
        nodes.push(node(b.clone(), vec![b.clone()]));
        nodes.push(node(format!("X{i}"), vec![a.clone(), b.clone()]));
        actions.push(ActionSpec {
            id: format!("x{i}"),
            output: format!("X{i}"),
            inputs: vec![a.clone(), b.clone()],
            cost: cost(),
            handover: BTreeMap::new(),
        });
        all_parts.extend([a, b]);
    }
    nodes.push(node("R".into(), all_parts));
    actions.push(ActionSpec {
        id: "r".into(),
        output: "R".into(),
        inputs: (0..pairs).map(|i| format!("X{i}")).collect(),
        cost: cost(),
        handover: BTreeMap::new(),
    });
    Instance {
        agents: names,
        nodes,
        root: "R".into(),
        actions,
        release: BTreeMap::new(),
    }
}

/// The packing bound of the pairs plus the root's least duration, and the optimum.
fn bound_and_optimum(instance: &Instance) -> Option<(f64, f64)> {
    let problem = instance.validate().ok()?;
    let table = Bounds::new(&problem);
    let pairs: Vec<u32> = problem.producers[problem.root]
        .iter()
        .flat_map(|&r| problem.actions[r].inputs.iter().map(|&u| u as u32))
        .collect();
    let root_least = table.own_duration[problem.root];
    let bound = table.packing.bound(&pairs) + root_least;
    Some((bound, Brute::new(instance).best(Objective::StepMax)))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn the_packing_of_independent_actions_is_their_best_steps(
        seed in any::<u64>(), pairs in 1usize..=5, agents in 1usize..=3,
    ) {
        let (bound, optimum) = bound_and_optimum(&flat_instance(seed, pairs, agents))
            .expect("a plain flat instance is valid");
        prop_assert_eq!(bound, optimum);
    }

    #[test]
    fn with_hand_overs_and_gaps_the_packing_stays_below_the_optimum(
        seed in any::<u64>(), pairs in 1usize..=5, agents in 1usize..=3, rough in any::<u64>(),
    ) {
        if let Some((bound, optimum)) = bound_and_optimum(&roughen(flat_instance(seed, pairs, agents), rough)) {
            prop_assert!(bound <= optimum + 1e-9, "bound {} above the optimum {}", bound, optimum);
        }
    }
}

/// With more distinct durations than the bound keeps bands for, durations are rounded
/// down to a kept one: still a lower bound, and close. One agent does everything, so the
/// pairs' best steps take exactly the sum of their durations.
#[test]
fn many_distinct_durations_are_rounded_down_never_up() {
    let mut instance = flat_instance(1, 300, 1);
    let mut sum = 0.0;
    for (i, action) in instance.actions.iter_mut().enumerate() {
        let time = 1.0 + i as f64 / 1000.0;
        action.cost.insert("w1".into(), Some(time));
        if action.id != "r" {
            sum += time;
        }
    }
    let problem = instance.validate().expect("valid");
    let table = Bounds::new(&problem);
    let pairs: Vec<u32> = problem.actions[problem.producers[problem.root][0]]
        .inputs
        .iter()
        .map(|&u| u as u32)
        .collect();
    let bound = table.packing.bound(&pairs);
    assert!(bound <= sum + 1e-9, "bound {bound} above the sum {sum}");
    assert!(
        bound >= sum - 300.0 * 0.002,
        "bound {bound} far below the sum {sum}"
    );
}
