//! The team-level planner, from the outside: on random small instances of every family and
//! objective its cost equals an exhaustive search written here independently, its plans are
//! valid and cost what they say; bad instances are refused naming the culprit; and the
//! `tandem plan` command line behaves as issue 6 describes, its capability-aware cost table
//! included (docs/capabilities.md).

mod anytime;
mod budget;
mod cli;
mod costs;
mod earliest_starts;
mod exhaustive;
mod flexhrc;
mod loads;
mod packing;
mod validation;
mod whole_seconds;
mod zero_and_release;

use exhaustive::{Brute, roughen, shared_instance};
use proptest::prelude::*;
use tandem::planner::astar::{Refined, Space};
use tandem::planner::bounds::{Bounds, Guide};
use tandem::planner::first::descend;
use tandem::planner::generate::{Family, generate};
use tandem::planner::improve::Improver;
use tandem::planner::makespan::TimeSpace;
use tandem::planner::steps::StepSpace;
use tandem::planner::{Instance, Objective, Options, Problem, solve};

fn assert_planner_matches_brute_force(instance: &Instance) -> Result<(), TestCaseError> {
    // Random gaps may leave no finite way to the root; such instances are refused.
    let Ok(problem) = instance.validate() else {
        return Ok(());
    };
    let brute = Brute::new(instance);
    for objective in Objective::ALL {
        let expected = brute.best(objective);
        for guide in [Guide::Ours, Guide::Paper] {
            let bound = start_bound(&problem, objective, guide);
            prop_assert!(
                bound <= expected + 1e-9,
                "{} {:?}: the start's bound {} exceeds the optimum {} on {}",
                objective,
                guide,
                bound,
                expected,
                instance.to_json()
            );
        }
        if objective == Objective::Makespan {
            assert_cut_bounds_hold(&problem, expected, instance)?;
        }
        assert_first_plans_are_valid(&problem, objective, expected, instance)?;
        for baseline in [false, true] {
            let outcome = solve(
                &problem,
                objective,
                Options {
                    baseline,
                    ..Options::default()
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

/// Both bounds of the search's start state: admissible, so never above the optimum.
fn start_bound(problem: &Problem, objective: Objective, guide: Guide) -> f64 {
    let table = Bounds::new(problem);
    fn both<S: Space>(space: &S) -> f64 {
        let start = space.start();
        space
            .quick_bound(&start)
            .max(space.bound(&start, f64::INFINITY).value())
    }
    match objective {
        Objective::Makespan => both(&TimeSpace::new(problem, &table, guide)),
        _ => both(&StepSpace::new(problem, &table, objective, guide)),
    }
}

/// The first plans the search starts from (the greedy descent, and for `makespan` the
/// improved list schedules) are valid and never cheaper than the optimum; the start's
/// bound refined through the loads test is never above it.
fn assert_first_plans_are_valid(
    problem: &Problem,
    objective: Objective,
    optimum: f64,
    instance: &Instance,
) -> Result<(), TestCaseError> {
    let table = Bounds::new(problem);
    let mut plans = Vec::new();
    if objective == Objective::Makespan {
        let space = TimeSpace::new(problem, &table, Guide::Ours);
        let floor = space.start_bound();
        prop_assert!(
            floor <= optimum + 1e-9,
            "start bound {} above {} on {}",
            floor,
            optimum,
            instance.to_json()
        );
        plans.extend(descend(&space).map(|(moves, _)| space.plan(&moves)));
        plans.extend(Improver::new(problem, &table, &plans, floor).map(|i| i.plan()));
    } else {
        let space = StepSpace::new(problem, &table, objective, Guide::Ours);
        plans.extend(descend(&space).map(|(moves, _)| space.plan(&moves)));
    }
    for plan in plans {
        prop_assert_eq!(
            plan.check(problem, objective),
            Ok(()),
            "{}",
            instance.to_json()
        );
        prop_assert!(
            plan.cost(objective) >= optimum - 1e-9,
            "{} on {}",
            objective,
            instance.to_json()
        );
    }
    Ok(())
}

/// The makespan bound asked only whether it passes some cost still to pay (`above`, as
/// the search asks at the front): never above the optimum, a stop short only past what was
/// asked, and the full bound whenever that is what was asked about.
fn assert_cut_bounds_hold(
    problem: &Problem,
    optimum: f64,
    instance: &Instance,
) -> Result<(), TestCaseError> {
    let table = Bounds::new(problem);
    let space = TimeSpace::new(problem, &table, Guide::Ours);
    let start = space.start();
    let full = space.bound(&start, f64::INFINITY);
    prop_assert!(matches!(full, Refined::Exact(_)));
    for above in [0.0, optimum / 2.0, optimum - 1.0, optimum, optimum + 1.0] {
        let cut = space.bound(&start, above);
        prop_assert!(
            cut.value() <= optimum + 1e-9,
            "asked above {}: {:?} exceeds the optimum {} on {}",
            above,
            cut,
            optimum,
            instance.to_json()
        );
        match cut {
            Refined::AtLeast(h) => prop_assert!(h > above, "{:?} asked above {}", cut, above),
            Refined::Exact(h) if full.value() <= above => prop_assert!(h >= full.value()),
            Refined::Exact(_) => {}
        }
    }
    Ok(())
}

fn small_family() -> impl Strategy<Value = (Family, usize, usize)> {
    prop_oneof![
        (3usize..=5, 1usize..=3).prop_map(|(n, k)| (Family::StronglyConnected, n, k)),
        (prop_oneof![Just(2usize), Just(4)], 1usize..=3).prop_map(|(n, k)| (Family::Binary, n, k)),
        (Just(8usize), 1usize..=2).prop_map(|(n, k)| (Family::Binary, n, k)),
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

/// Caught the loads table clipping an agent's room (its load plus a tail) by its total
/// load: with leaves of cost 0 and a hand-over at the root it claimed 27 where 26 is
/// the optimum.
#[test]
fn the_loads_bound_stays_below_the_optimum_with_free_leaves_and_a_hand_over_at_the_root() {
    let instance = generate(Family::Binary, 8, 2, 1890652634966712335).expect("generated");
    let instance = roughen(instance, 1811946947957259061);
    assert_planner_matches_brute_force(&instance).expect("matches");
}

#[test]
fn binary_eight_parts_with_three_agents_matches_the_exhaustive_optimum() {
    for seed in 1..=2 {
        let instance = generate(Family::Binary, 8, 3, seed).expect("generated");
        assert_planner_matches_brute_force(&instance).expect("matches");
    }
}

/// A random job-like graph: subassemblies built from any earlier ones, so that one may
/// feed several actions, with one or two ways to build each.
fn random_graph(seed: u64, agents: usize) -> Instance {
    use tandem::planner::instance::{ActionSpec, NodeSpec};
    let mut rng = tandem::planner::generate::SplitMix64::new(seed);
    let names: Vec<String> = (1..=agents).map(|k| format!("w{k}")).collect();
    let atoms = rng.between(2, 3) as usize;
    let built = rng.between(2, 4) as usize;
    let mut nodes: Vec<NodeSpec> = (0..atoms)
        .map(|k| NodeSpec {
            id: format!("p{k}"),
            parts: vec![format!("p{k}")],
        })
        .collect();
    let mut actions = Vec::new();
    for k in 0..built {
        let id = format!("n{k}");
        let mut parts = vec![id.clone()];
        for way in 0..rng.between(1, 2) {
            let count = rng.between(1, 2.min(nodes.len() as u64)) as usize;
            let mut inputs: Vec<String> = Vec::new();
            while inputs.len() < count {
                let pick = nodes[rng.between(0, nodes.len() as u64 - 1) as usize]
                    .id
                    .clone();
                if !inputs.contains(&pick) {
                    inputs.push(pick);
                }
            }
            for input in &inputs {
                let node = nodes
                    .iter()
                    .find(|n| &n.id == input)
                    .map(|n| n.parts.clone());
                parts.extend(node.unwrap_or_default());
            }
            actions.push(ActionSpec {
                id: format!("a{k}{way}"),
                output: id.clone(),
                inputs,
                cost: names
                    .iter()
                    .map(|w| (w.clone(), Some(rng.between(1, 20) as f64)))
                    .collect(),
                handover: Default::default(),
            });
        }
        parts.sort();
        parts.dedup();
        nodes.push(NodeSpec { id, parts });
    }
    // The root needs the last two built subassemblies, so something is usually shared.
    let root_inputs: Vec<String> = nodes.iter().rev().take(2).map(|n| n.id.clone()).collect();
    nodes.push(NodeSpec {
        id: "root".into(),
        parts: vec!["root".into(), "p0".into()],
    });
    actions.push(ActionSpec {
        id: "r".into(),
        output: "root".into(),
        inputs: root_inputs,
        cost: names
            .iter()
            .map(|w| (w.clone(), Some(rng.between(1, 20) as f64)))
            .collect(),
        handover: Default::default(),
    });
    Instance {
        agents: names,
        nodes,
        root: "root".into(),
        actions,
        release: Default::default(),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn on_random_job_like_graphs_the_planner_finds_the_exhaustive_optimum(
        seed in any::<u64>(), agents in 1usize..=3, rough in any::<u64>(), plain in any::<bool>(),
    ) {
        let instance = random_graph(seed, agents);
        let instance = if plain { instance } else { roughen(instance, rough) };
        assert_planner_matches_brute_force(&instance)?;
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

/// The root's r2 brings B's part from nowhere, so piece B is not needed: a bound that
/// counted the way up from every piece within the root (B's through r1, 10 s) would
/// overestimate the optimum (r2, 1 s).
#[test]
fn a_part_from_nowhere_makes_a_piece_unneeded() {
    let instance = Instance::from_json(
        r#"{"agents": ["w1"],
            "nodes": [{"id": "A", "parts": ["A"]}, {"id": "B", "parts": ["B"]},
                      {"id": "R", "parts": ["A", "B"]}],
            "root": "R",
            "actions": [
              {"id": "r1", "output": "R", "inputs": ["A", "B"], "cost": {"w1": 10}},
              {"id": "r2", "output": "R", "inputs": ["A"], "cost": {"w1": 1}}]}"#,
    )
    .expect("parses");
    assert_planner_matches_brute_force(&instance).expect("matches the exhaustive search");
    let problem = instance.validate().expect("valid");
    assert!(problem.tree_like);
    let outcome = solve(&problem, Objective::Makespan, Options::default());
    assert_eq!(outcome.cost, Some(1.0));
}
