//! The `makespan` incumbent (docs/planner.md, "Anytime"): the best of the list schedules
//! of two ways (least relaxed finish, least work) and of the plans it is seeded with
//! (the greedy descent's), improved by a seeded local search over recipes that changes
//! one thing about one action of the plan at a time (its agent, its priority, or its
//! output's producer) and keeps the change unless the plan gets longer. When the agents'
//! loads relaxation gives an allocation, a second walk starts from it. A burst of tries
//! comes first; then the search asks for more every few expansions, until the plan
//! reaches the start's lower bound or a long run of tries brings nothing better. Tries
//! are counted, not timed, so the answer does not depend on the machine. It owns the
//! search over recipes; `listing` turns a recipe into a schedule.

use super::bounds::Bounds;
use super::first::Incumbent;
use super::generate::SplitMix64;
use super::listing::{Lister, Recipe, Schedule};
use super::plan::Plan;
use super::problem::Problem;

/// Tries of the first burst, per action of the way.
const FIRST_TRIES_PER_ACTION: usize = 20;

/// Targets above the floor, one unit apart, at which the loads relaxation's allocation
/// gives a first recipe.
const RELAXED_TARGETS: usize = 4;

/// Tries without a better plan, per action of the way, after which improving stops.
const PATIENCE_PER_ACTION: usize = 2_000;

pub struct Improver<'a> {
    lister: Lister<'a>,
    walks: Vec<Walk>,
    best: Schedule,
    /// A lower bound on every plan: once reached, nothing is left to improve.
    floor: f64,
    patience: usize,
}

/// One local search: the recipe tried from and its schedule (never longer than the last
/// kept), its own best, and its own random draws.
struct Walk {
    current: (Recipe, Schedule),
    best: f64,
    rng: SplitMix64,
    tries_since_better: usize,
}

impl Walk {
    fn new(current: (Recipe, Schedule)) -> Walk {
        Walk {
            best: current.1.makespan,
            current,
            rng: SplitMix64::new(1),
            tries_since_better: 0,
        }
    }
}

impl<'a> Improver<'a> {
    /// The incumbent of `problem`, or `None` if no way reaches the root. `seeds` are plans
    /// found otherwise (their agents kept, their order of starts as priorities).
    pub fn new(
        problem: &'a Problem,
        bounds: &'a Bounds,
        seeds: &[Plan],
        floor: f64,
    ) -> Option<Improver<'a>> {
        let lister = Lister { problem, bounds };
        let n = problem.actions.len();
        let by_way = |by_work| {
            let producer = lister.way(by_work);
            let priority = lister.tails(&lister.needed(&producer));
            Recipe {
                producer,
                priority,
                agent: vec![None; n],
            }
        };
        let by_seed = |plan: &Plan| {
            let mut recipe = Recipe {
                producer: vec![None; problem.subassemblies.len()],
                priority: vec![0.0; n],
                agent: vec![None; n],
            };
            for e in plan.entries.iter().filter(|e| e.hands_to.is_none()) {
                recipe.producer[problem.actions[e.action].output] = Some(e.action as u32);
                recipe.priority[e.action] = -e.start;
                recipe.agent[e.action] = Some(e.agent as u16);
            }
            recipe
        };
        // The loads relaxation's allocations at the floor and a little above it, each
        // action on its agent there, longest tail first (the relaxation's order).
        let relaxed = |extra: usize| {
            let loads = bounds.loads.as_ref()?;
            let todo = loads.todo(problem, |v| problem.is_atomic(v))?;
            let target = floor + extra as f64 * loads.unit;
            let given = loads.assign(&todo, &problem.release, target)?;
            let mut recipe = by_way(false);
            for (&(a, agent), &(_, tail)) in given.iter().zip(&todo.actions) {
                recipe.agent[a as usize] = Some(agent);
                recipe.priority[a as usize] = f64::from(tail);
            }
            Some(recipe)
        };
        let shortest = |recipes: Vec<Recipe>| {
            (recipes.into_iter())
                .filter_map(|r| lister.schedule(&r).map(|s| (r, s)))
                .min_by(|a, b| a.1.makespan.total_cmp(&b.1.makespan))
        };
        let first = [by_way(false), by_way(true)]
            .into_iter()
            .chain(seeds.iter().map(by_seed));
        let current = shortest(first.collect())?;
        // On binary 64/3 neither start's walk finds what the other's does (seed 3: the
        // optimum only from the relaxation's; seeds 1 and 4 only from the other).
        let second = shortest((0..RELAXED_TARGETS).filter_map(relaxed).collect());
        let actions = current.1.placed.len().max(1);
        let walks: Vec<Walk> = std::iter::once(current)
            .chain(second)
            .map(Walk::new)
            .collect();
        let best = (walks.iter().map(|w| &w.current.1))
            .min_by(|a, b| a.makespan.total_cmp(&b.makespan))?
            .clone();
        let mut improver = Improver {
            lister,
            walks,
            best,
            floor,
            patience: PATIENCE_PER_ACTION * actions,
        };
        improver.improve(FIRST_TRIES_PER_ACTION * actions);
        Some(improver)
    }

    /// The best plan found.
    pub fn plan(&self) -> Plan {
        self.lister.plan(&self.best)
    }

    /// Changes one thing about one action of `walk`'s current plan, at random; false if
    /// nothing changed.
    fn change(&self, walk: &mut Walk, recipe: &mut Recipe) -> bool {
        let p = self.lister.problem;
        let placed = &walk.current.1.placed;
        let rng = &mut walk.rng;
        let mut pick = |n: usize| rng.between(0, n as u64 - 1) as usize;
        if placed.is_empty() {
            return false;
        }
        let (assignment, _, _) = placed[pick(placed.len())];
        let action = assignment.action as usize;
        match pick(10) {
            // Another agent than the one it has.
            0..=3 => {
                let others: Vec<usize> = (p.efforts(action).map(|(w, _)| w))
                    .filter(|&w| w != usize::from(assignment.agent))
                    .collect();
                if others.is_empty() {
                    return false;
                }
                recipe.agent[action] = Some(others[pick(others.len())] as u16);
            }
            // The priority of another action of the plan: placed earlier or later.
            4..=6 => {
                let other = placed[pick(placed.len())].0.action as usize;
                recipe.priority.swap(action, other);
            }
            // Whichever agent finishes it earliest.
            7 | 8 => recipe.agent[action] = None,
            // Another way to build its output, the new actions' priorities their tails.
            _ => {
                let output = p.actions[action].output;
                let others: Vec<usize> = (p.producers[output].iter())
                    .copied()
                    .filter(|&a| a != action && self.lister.bounds.action_duration[a].is_finite())
                    .collect();
                if others.is_empty() {
                    return false;
                }
                recipe.producer[output] = Some(others[pick(others.len())] as u32);
                let needed = self.lister.needed(&recipe.producer);
                let tails = self.lister.tails(&needed);
                for a in needed {
                    if !placed.iter().any(|x| x.0.action as usize == a) {
                        recipe.priority[a] = tails[a];
                    }
                }
            }
        }
        true
    }
}

impl Incumbent for Improver<'_> {
    fn cost(&self) -> Option<f64> {
        Some(self.best.makespan)
    }

    /// Each walk works for `tries`.
    fn improve(&mut self, tries: usize) -> Option<f64> {
        let before = self.best.makespan;
        let mut walks = std::mem::take(&mut self.walks);
        for walk in &mut walks {
            self.walk(walk, tries);
        }
        self.walks = walks;
        (self.best.makespan < before).then_some(self.best.makespan)
    }
}

impl Improver<'_> {
    fn walk(&mut self, walk: &mut Walk, tries: usize) {
        for _ in 0..tries {
            if walk.tries_since_better >= self.patience || self.best.makespan <= self.floor + 1e-9 {
                break;
            }
            walk.tries_since_better += 1;
            let mut trial = walk.current.0.clone();
            if !self.change(walk, &mut trial) {
                continue;
            }
            let Some(tried) = self.lister.schedule(&trial) else {
                continue;
            };
            if tried.makespan <= walk.current.1.makespan {
                if tried.makespan < walk.best {
                    walk.best = tried.makespan;
                    walk.tries_since_better = 0;
                }
                if tried.makespan < self.best.makespan {
                    self.best = tried.clone();
                }
                walk.current = (trial, tried);
            }
        }
    }
}
