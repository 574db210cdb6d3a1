//! What a search stopped short answers (docs/planner.md, "Anytime"): its plan, valid, with
//! the best bound proved and the gap between them; and the binary family's `makespan`,
//! which the loads bound and the first plans let the search prove.

use tandem::planner::generate::{Family, generate};
use tandem::planner::{Objective, Options, solve};

#[test]
fn a_search_stopped_short_reports_its_bound_and_the_gap_to_it() {
    let problem = generate(Family::Chain, 20, 3, 5)
        .expect("generated")
        .validate()
        .expect("valid");
    let budget = Options {
        expansions: Some(50),
        ..Options::default()
    };
    let stopped = solve(&problem, Objective::Makespan, budget);
    assert!(!stopped.optimal);
    let cost = stopped.cost.expect("the first plan at least");
    assert_eq!(stopped.plan.check(&problem, Objective::Makespan), Ok(()));
    assert!(
        stopped.bound > 0.0 && stopped.bound <= cost,
        "{} {cost}",
        stopped.bound
    );
    assert_eq!(stopped.gap(), Some((cost - stopped.bound) / cost));
    let full = solve(&problem, Objective::Makespan, Options::default());
    assert!(full.optimal);
    assert!(stopped.bound <= full.cost.expect("optimal") && full.gap() == Some(0.0));
}

/// The optima OR-Tools CP-SAT proves for seeds 1 to 5 (benches/cpsat.sh).
#[test]
fn binary_32_parts_with_two_agents_is_proved_optimal_for_makespan() {
    for (seed, optimum) in [(1, 123.0), (2, 105.0), (3, 123.0), (4, 103.0), (5, 95.0)] {
        let problem = generate(Family::Binary, 32, 2, seed)
            .expect("generated")
            .validate()
            .expect("valid");
        let outcome = solve(&problem, Objective::Makespan, Options::default());
        assert!(outcome.optimal, "seed {seed}");
        assert_eq!(outcome.cost, Some(optimum), "seed {seed}");
        assert_eq!(outcome.plan.check(&problem, Objective::Makespan), Ok(()));
    }
}
