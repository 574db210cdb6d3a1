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
