use tandem::planner::astar::Space;
use tandem::planner::bounds::{Bounds, Guide};
use tandem::planner::generate::{Family, generate};
use tandem::planner::steps::StepSpace;
use tandem::planner::{Objective, Options, solve};
fn main() {
    for seed in 1..=5 {
        let p = generate(Family::Binary, 32, 2, seed)
            .unwrap()
            .validate()
            .unwrap();
        let b = Bounds::new(&p);
        let s = StepSpace::new(&p, &b, Objective::StepMax, Guide::Ours);
        let h = s.quick_bound(&s.start());
        let o = solve(&p, Objective::StepMax, Options::default());
        let work: f64 = b.action_duration.iter().sum();
        println!(
            "seed {seed} h0 {h} opt {:?} exp {} sumdur {work} cp {}",
            o.cost, o.expanded, b.critical[p.root]
        );
    }
}
