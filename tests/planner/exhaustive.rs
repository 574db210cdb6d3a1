//! The exhaustive search the planner is checked against, written independently of it on
//! the instance's JSON model, and the random roughening of generated instances.

use std::collections::{BTreeMap, HashMap};

use tandem::planner::generate::SplitMix64;
use tandem::planner::instance::{ActionSpec, NodeSpec};
use tandem::planner::{Instance, Objective};

// ---------------------------------------------------------------------------------------
// The exhaustive search: every choice of producing actions, every agent and helper for
// each, and then every order (makespan), every split into steps (step-max), or none (total).

pub struct Brute<'a> {
    instance: &'a Instance,
    node: HashMap<&'a str, usize>,
}

/// (action, doer, helper, doer's time, helper's time)
type Pick = (usize, usize, Option<usize>, f64, f64);

impl<'a> Brute<'a> {
    pub fn new(instance: &'a Instance) -> Self {
        let node = instance
            .nodes
            .iter()
            .enumerate()
            .map(|(i, n)| (n.id.as_str(), i))
            .collect();
        Brute { instance, node }
    }

    fn atomic(&self, id: &str) -> bool {
        self.instance.nodes[self.node[id]].parts.len() == 1
    }

    pub fn best(&self, objective: Objective) -> f64 {
        let mut best = f64::INFINITY;
        let root = self.instance.root.as_str();
        self.select(
            vec![root],
            &mut BTreeMap::new(),
            &mut |chosen: &[usize]| {
                self.assign(chosen, &mut Vec::new(), &mut |picks: &[Pick]| {
                    best = best.min(self.cost(picks, objective));
                });
            },
        );
        best
    }

    /// Every way to pick one producing action for each subassembly the root needs.
    fn select(
        &self,
        mut todo: Vec<&'a str>,
        chosen: &mut BTreeMap<&'a str, usize>,
        visit: &mut dyn FnMut(&[usize]),
    ) {
        let Some(node) = todo.pop() else {
            visit(&chosen.values().copied().collect::<Vec<_>>());
            return;
        };
        if self.atomic(node) || chosen.contains_key(node) {
            return self.select(todo, chosen, visit);
        }
        for (a, action) in self
            .instance
            .actions
            .iter()
            .enumerate()
            .filter(|(_, a)| a.output == node)
        {
            chosen.insert(node, a);
            let mut next = todo.clone();
            next.extend(action.inputs.iter().map(String::as_str));
            self.select(next, chosen, visit);
            chosen.remove(node);
        }
    }

    fn assign(&self, chosen: &[usize], picks: &mut Vec<Pick>, visit: &mut dyn FnMut(&[Pick])) {
        let Some((&a, rest)) = chosen.split_first() else {
            return visit(picks);
        };
        let action = &self.instance.actions[a];
        for (w, name) in self.instance.agents.iter().enumerate() {
            let Some(Some(cost)) = action.cost.get(name) else {
                continue;
            };
            match action.handover.get(name) {
                None => {
                    picks.push((a, w, None, *cost, 0.0));
                    self.assign(rest, picks, visit);
                    picks.pop();
                }
                Some(&h) => {
                    for helper in (0..self.instance.agents.len()).filter(|&x| x != w) {
                        picks.push((a, w, Some(helper), cost + h, h));
                        self.assign(rest, picks, visit);
                        picks.pop();
                    }
                }
            }
        }
    }

    /// Indices of the picks whose outputs pick `i` consumes.
    fn inputs_of(&self, picks: &[Pick], i: usize) -> Vec<usize> {
        let inputs = &self.instance.actions[picks[i].0].inputs;
        (0..picks.len())
            .filter(|&j| inputs.contains(&self.instance.actions[picks[j].0].output))
            .collect()
    }

    fn cost(&self, picks: &[Pick], objective: Objective) -> f64 {
        let n = picks.len();
        let needs: Vec<Vec<usize>> = (0..n).map(|i| self.inputs_of(picks, i)).collect();
        match objective {
            Objective::Total => picks.iter().map(|p| p.3 + p.4).sum(),
            Objective::Makespan => {
                let release: Vec<f64> = self
                    .instance
                    .agents
                    .iter()
                    .map(|a| self.instance.release.get(a).copied().unwrap_or(0.0))
                    .collect();
                let mut best = f64::INFINITY;
                orders(n, &needs, &mut Vec::new(), &mut |order: &[usize]| {
                    let (mut free, mut end) = (release.clone(), vec![0.0f64; n]);
                    for &i in order {
                        let (_, w, helper, d, h) = picks[i];
                        let mut start = needs[i].iter().map(|&j| end[j]).fold(free[w], f64::max);
                        if let Some(x) = helper {
                            start = start.max(free[x]);
                            free[x] = start + h;
                        }
                        end[i] = start + d;
                        free[w] = end[i];
                    }
                    best = best.min(end.iter().copied().fold(0.0, f64::max));
                });
                best
            }
            Objective::StepMax => {
                let mut memo = HashMap::new();
                steps(picks, &needs, 0, &mut memo)
            }
        }
    }
}

/// Every order of `n` picks with each after the picks it needs.
fn orders(n: usize, needs: &[Vec<usize>], order: &mut Vec<usize>, visit: &mut dyn FnMut(&[usize])) {
    if order.len() == n {
        return visit(order);
    }
    for i in 0..n {
        if !order.contains(&i) && needs[i].iter().all(|j| order.contains(j)) {
            order.push(i);
            orders(n, needs, order, visit);
            order.pop();
        }
    }
}

/// Least sum of step maxima to do the picks not in `done`, each step using distinct agents.
fn steps(picks: &[Pick], needs: &[Vec<usize>], done: u32, memo: &mut HashMap<u32, f64>) -> f64 {
    let n = picks.len();
    if done == (1u32 << n) - 1 {
        return 0.0;
    }
    if let Some(&c) = memo.get(&done) {
        return c;
    }
    let ready: Vec<usize> = (0..n)
        .filter(|&i| done & (1 << i) == 0 && needs[i].iter().all(|&j| done & (1 << j) != 0))
        .collect();
    let mut best = f64::INFINITY;
    for subset in 1u32..(1 << ready.len()) {
        let members: Vec<usize> = (0..ready.len())
            .filter(|&k| subset & (1 << k) != 0)
            .map(|k| ready[k])
            .collect();
        let mut agents: Vec<usize> = members
            .iter()
            .flat_map(|&i| std::iter::once(picks[i].1).chain(picks[i].2))
            .collect();
        let count = agents.len();
        agents.sort_unstable();
        agents.dedup();
        if agents.len() < count {
            continue;
        }
        let length = members.iter().map(|&i| picks[i].3).fold(0.0, f64::max);
        let mask = members.iter().fold(done, |m, &i| m | 1 << i);
        best = best.min(length + steps(picks, needs, mask, memo));
    }
    memo.insert(done, best);
    best
}

// ---------------------------------------------------------------------------------------
// Random small instances: a family, then random hand-overs, gaps, costs of 0 (the cell's
// running tasks and finishing actions) and release times, some of them later than the
// optimum and some on an agent that can do nothing (its release must cost nothing).

pub fn roughen(mut instance: Instance, seed: u64) -> Instance {
    let mut rng = SplitMix64::new(seed);
    let agents = instance.agents.clone();
    for action in &mut instance.actions {
        for agent in &agents {
            match rng.between(0, 11) {
                0 => {
                    action.cost.insert(agent.clone(), None);
                }
                1 | 2 => {
                    action
                        .handover
                        .insert(agent.clone(), rng.between(1, 8) as f64);
                }
                3 | 4 => {
                    action.cost.insert(agent.clone(), Some(0.0));
                }
                _ => {}
            }
        }
    }
    for agent in &agents {
        match rng.between(0, 5) {
            0 | 1 => {
                instance
                    .release
                    .insert(agent.clone(), rng.between(1, 10) as f64);
            }
            2 => {
                instance
                    .release
                    .insert(agent.clone(), rng.between(20, 80) as f64);
            }
            _ => {}
        }
    }
    if rng.between(0, 3) == 0 {
        // An agent able to do no action (it may still hand parts over), busy until some time.
        instance.agents.push("idle".into());
        instance
            .release
            .insert("idle".into(), rng.between(1, 80) as f64);
    }
    instance
}

/// A job-like graph where one subassembly feeds two actions: S is needed by T1 and T2.
pub fn shared_instance(seed: u64, agents: usize) -> Instance {
    let mut rng = SplitMix64::new(seed);
    let names: Vec<String> = (1..=agents).map(|k| format!("w{k}")).collect();
    let node = |id: &str, parts: &[&str]| NodeSpec {
        id: id.into(),
        parts: parts.iter().map(|p| p.to_string()).collect(),
    };
    let mut action = |id: &str, output: &str, inputs: &[&str]| ActionSpec {
        id: id.into(),
        output: output.into(),
        inputs: inputs.iter().map(|i| i.to_string()).collect(),
        cost: names
            .iter()
            .map(|w| (w.clone(), Some(rng.between(1, 20) as f64)))
            .collect(),
        handover: BTreeMap::new(),
    };
    let actions = vec![
        action("s", "S", &["A", "B"]),
        action("t1", "T1", &["S", "C"]),
        action("t2", "T2", &["S", "D"]),
        action("t2b", "T2", &["B", "D"]),
        action("r", "R", &["T1", "T2"]),
    ];
    Instance {
        agents: names.clone(),
        nodes: vec![
            node("A", &["A"]),
            node("B", &["B"]),
            node("C", &["C"]),
            node("D", &["D"]),
            node("S", &["A", "B"]),
            node("T1", &["A", "B", "C"]),
            node("T2", &["A", "B", "D"]),
            node("R", &["A", "B", "C", "D"]),
        ],
        root: "R".into(),
        actions,
        release: BTreeMap::new(),
    }
}
