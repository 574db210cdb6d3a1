//! The agents' loads test of the `makespan` bound (docs/planner.md, bound 8), against a
//! brute force of the relaxation it decides: every assignment of the actions certainly
//! still to do, each agent doing its share longest tail first from when it is free. With
//! up to three agents the test admits exactly the makespans some assignment meets; with
//! more it never refuses one that is met. With three, the allocation it gives for a target
//! meets that target.

use proptest::prelude::*;
use tandem::planner::Instance;
use tandem::planner::bounds::Bounds;
use tandem::planner::generate::{Family, SplitMix64, generate};
use tandem::planner::loads::Scratch;

/// The least makespan of the relaxation: over every assignment, the latest end plus tail
/// of an action, each agent's actions in order of tail, longest first.
fn relaxed_optimum(durations: &[Vec<Option<f64>>], tails: &[f64], free: &[f64]) -> f64 {
    let agents = free.len();
    let n = durations.len();
    let mut best = f64::INFINITY;
    let mut choice = vec![0usize; n];
    'each: loop {
        let mut end = free.to_vec();
        let mut worst = 0.0f64;
        // Actions come longest tail first, so each agent meets its share in that order.
        for (a, &w) in choice.iter().enumerate() {
            let Some(d) = durations[a][w] else {
                worst = f64::INFINITY;
                break;
            };
            end[w] += d;
            worst = worst.max(end[w] + tails[a]);
        }
        best = best.min(worst);
        for digit in choice.iter_mut() {
            *digit += 1;
            if *digit < agents {
                continue 'each;
            }
            *digit = 0;
        }
        return best;
    }
}

/// A binary instance whose agents are free at times drawn (0-12) from `seed ^ salt`
/// rather than all at 0.
fn binary_with_releases(parts: usize, agents: usize, seed: u64, salt: u64) -> Instance {
    let mut instance = generate(Family::Binary, parts, agents, seed).expect("generated");
    let mut rng = SplitMix64::new(seed ^ salt);
    for w in &instance.agents {
        instance
            .release
            .insert(w.clone(), rng.between(0, 12) as f64);
    }
    instance
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn the_loads_test_admits_exactly_the_makespans_the_relaxation_allows(
        parts in prop_oneof![Just(4usize), Just(8)], agents in 1usize..=4, seed in any::<u64>(),
    ) {
        let instance = binary_with_releases(parts, agents, seed, 0x5eed);
        let problem = instance.validate().expect("valid");
        let bounds = Bounds::new(&problem);
        let loads = bounds.loads.as_ref().expect("a binary root has one way");
        let todo = loads.todo(&problem, |v| problem.is_atomic(v)).expect("all to do");
        let durations: Vec<Vec<Option<f64>>> = (todo.actions.iter())
            .map(|&(a, _)| (0..agents).map(|w| problem.effort(a as usize, w).map(|e| e.duration)).collect())
            .collect();
        let tails: Vec<f64> = todo.actions.iter().map(|&(_, q)| f64::from(q)).collect();
        let optimum = relaxed_optimum(&durations, &tails, &problem.release);
        let mut scratch = Scratch::default();
        let least = (0..2000)
            .map(f64::from)
            .find(|&t| loads.fits(&todo, &problem.release, t, &mut scratch))
            .expect("some target fits");
        if agents <= 3 {
            prop_assert_eq!(least, optimum, "{}", instance.to_json());
        } else {
            prop_assert!(least <= optimum, "{} > {} on {}", least, optimum, instance.to_json());
        }
    }

    #[test]
    fn the_allocation_given_for_a_target_meets_it_in_the_relaxation(
        parts in prop_oneof![Just(4usize), Just(8), Just(16)], seed in any::<u64>(),
    ) {
        let instance = binary_with_releases(parts, 3, seed, 0xa110c);
        let problem = instance.validate().expect("valid");
        let bounds = Bounds::new(&problem);
        let loads = bounds.loads.as_ref().expect("a binary root has one way");
        let todo = loads.todo(&problem, |v| problem.is_atomic(v)).expect("all to do");
        let mut scratch = Scratch::default();
        // Past every release, where the test is the exact three-agent one, up to a few
        // seconds past the least target it admits.
        let released = problem.release.iter().copied().fold(0.0, f64::max);
        let mut admitted = 0;
        for target in (0..2000).map(f64::from).filter(|&t| t >= released) {
            let fits = loads.fits(&todo, &problem.release, target, &mut scratch);
            admitted += usize::from(fits);
            if admitted > 5 {
                break;
            }
            let given = loads.assign(&todo, &problem.release, target);
            prop_assert_eq!(fits, given.is_some(), "target {} on {}", target, instance.to_json());
            let Some(given) = given else { continue };
            // Each agent's share longest tail first, from when it is free.
            let mut end = problem.release.clone();
            for (&(a, agent), &(b, tail)) in given.iter().zip(&todo.actions) {
                prop_assert_eq!(a, b);
                let duration = problem.effort(a as usize, usize::from(agent)).expect("able").duration;
                end[usize::from(agent)] += duration;
                prop_assert!(end[usize::from(agent)] + f64::from(tail) <= target);
            }
        }
    }
}
