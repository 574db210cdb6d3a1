//! A search stopped by its expansion budget (what the cell's policy uses) gives the same
//! plan every time, however long each expansion took, and says it is not proved optimal.

use tandem::planner::generate::{Family, generate};
use tandem::planner::{Objective, Options, solve};

#[test]
fn a_search_stopped_by_its_expansion_budget_answers_the_same_every_time() {
    let problem = generate(Family::Chain, 14, 3, 1)
        .expect("generated")
        .validate()
        .expect("a valid instance");
    let full = solve(&problem, Objective::Makespan, Options::default());
    assert!(full.optimal && full.expanded > 40, "{}", full.expanded);
    let budget = Options {
        expansions: Some(full.expanded / 2),
        ..Options::default()
    };
    let first = solve(&problem, Objective::Makespan, budget);
    assert!(!first.optimal);
    assert_eq!(first.expanded, full.expanded / 2);
    let cost = first.cost.expect("a plan, completed greedily if need be");
    assert!(cost >= full.cost.expect("optimal") - 1e-9);
    first
        .plan
        .check(&problem, Objective::Makespan)
        .expect("the plan is valid");
    for _ in 0..3 {
        let again = solve(&problem, Objective::Makespan, budget);
        assert_eq!((again.cost, &again.plan), (first.cost, &first.plan));
    }
}
