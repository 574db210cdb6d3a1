//! Which tasks some way of finishing the job still needs (scheduling.md section 3).
//!
//! A *way of finishing* is a derivation in the AND/OR graph: a final task, and for every
//! task in it one alternative at each OR of its precedence, whose tasks are in it too; done
//! tasks need nothing more, and an OR that already holds through done tasks needs none of
//! its other alternatives. A way must *use* every running task (reach it from the end),
//! since running work cannot be taken back. A task is needed when some such way reaches it.
//!
//! Computing this exactly is a search: the running tasks must be reached through one
//! consistent choice at every OR, and two of them may need different choices at a shared
//! task. The search only branches at ORs with a running task below them, and what it finds
//! is a handful of choice sets; the needed tasks are then one walk down from the end per
//! set. On a pathological graph the search is cut short (see `BUDGET`) and then keeps only
//! the choices that separate running tasks, which stays safe: a task is never called needed
//! unless a way needs it, it may only be let go early, and a blocked run brings discarded
//! work back.

use super::graph::{Graph, Node, NodeIx, Owner, TaskIx};

/// What a task is to the search.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Class {
    /// Done: needs nothing, counts as holding.
    Done,
    /// Running: every way must use it.
    Running,
    /// Not started and may be done: a way may include it.
    Open,
    /// Not started and may not be done (failed, discarded, its actor away, above the level).
    Closed,
}

/// How many search steps before the search keeps only the choices that separate running
/// tasks. Real jobs need a few dozen.
const BUDGET: usize = 20_000;

/// The open tasks that some way of finishing needs, or `None` when no way uses every
/// running task (or no way is left at all).
pub fn needed(graph: &Graph, class: &[Class]) -> Option<Vec<bool>> {
    let look = Look::new(graph, class);
    if !look.feasible[graph.end] {
        return None;
    }
    let mut needed = vec![false; class.len()];
    if look.holds[graph.end] {
        return Some(needed);
    }
    let running: Vec<TaskIx> = (0..class.len())
        .filter(|&t| class[t] == Class::Running)
        .collect();
    let choice_sets = if running.is_empty() {
        vec![Vec::new()]
    } else {
        let masks = Masks::new(&look, &running);
        if masks.node[graph.end] != masks.all {
            return None;
        }
        let found = masks
            .search(&look, false)
            .or_else(|_| masks.search(&look, true))
            .unwrap_or_else(|partial| partial);
        if found.is_empty() {
            return None;
        }
        found
    };
    for choices in &choice_sets {
        look.walk_down(choices, &mut needed);
    }
    Some(needed)
}

/// Which nodes can hold (`feasible`) and which already hold (`holds`).
struct Look<'g> {
    graph: &'g Graph,
    class: &'g [Class],
    feasible: Vec<bool>,
    holds: Vec<bool>,
}

impl<'g> Look<'g> {
    fn new(graph: &'g Graph, class: &'g [Class]) -> Look<'g> {
        let mut look = Look {
            graph,
            class,
            feasible: vec![false; graph.nodes.len()],
            holds: vec![false; graph.nodes.len()],
        };
        let mut task_feasible = vec![false; class.len()];
        for &t in &graph.topo {
            look.eval(graph.roots[t], &task_feasible);
            task_feasible[t] = match class[t] {
                Class::Done | Class::Running => true,
                Class::Open => look.feasible[graph.roots[t]],
                Class::Closed => false,
            };
        }
        look.eval(graph.end, &task_feasible);
        look
    }

    fn eval(&mut self, n: NodeIx, task_feasible: &[bool]) {
        let (feasible, holds) = match &self.graph.nodes[n] {
            Node::True => (true, true),
            Node::Atom(t) => (
                task_feasible.get(*t).copied().unwrap_or(false),
                self.class.get(*t) == Some(&Class::Done),
            ),
            Node::And(cs) | Node::Or(cs) => {
                cs.iter().for_each(|&c| self.eval(c, task_feasible));
                let is_and = matches!(self.graph.nodes[n], Node::And(_));
                let fold = |v: &[bool]| {
                    if is_and {
                        cs.iter().all(|&c| v[c])
                    } else {
                        cs.iter().any(|&c| v[c])
                    }
                };
                (fold(&self.feasible), fold(&self.holds))
            }
        };
        self.feasible[n] = feasible;
        self.holds[n] = holds;
    }

    /// Marks the open tasks reachable from the end, following only `choices` at the ORs
    /// they fix.
    fn walk_down(&self, choices: &[(NodeIx, NodeIx)], needed: &mut [bool]) {
        let mut seen = vec![false; self.graph.nodes.len()];
        let mut stack = vec![self.graph.end];
        while let Some(n) = stack.pop() {
            if seen[n] || self.holds[n] || !self.feasible[n] {
                continue;
            }
            seen[n] = true;
            match &self.graph.nodes[n] {
                Node::True => {}
                Node::Atom(t) => {
                    if self.class[*t] == Class::Open {
                        needed[*t] = true;
                        stack.push(self.graph.roots[*t]);
                    }
                }
                Node::And(cs) => stack.extend(cs),
                Node::Or(cs) => match choices.iter().find(|(or, _)| *or == n) {
                    Some(&(_, c)) => stack.push(c),
                    None => stack.extend(cs),
                },
            }
        }
    }
}

/// For each node, which running tasks lie below it on a route that can still lead to the
/// end (one bit per running task).
struct Masks {
    node: Vec<u64>,
    bit: Vec<u64>,
    all: u64,
}

/// The alternative taken at each OR a way fixes: (OR node, the part taken).
type Choices = Vec<(NodeIx, NodeIx)>;

/// One branch of the search: what is left to expand, the choices made, what is covered.
#[derive(Clone)]
struct Branch {
    agenda: Vec<Item>,
    choices: Choices,
    expanded: Vec<TaskIx>,
    covered: u64,
}

#[derive(Clone, Copy)]
enum Item {
    Node(NodeIx),
    Task(TaskIx),
}

impl Masks {
    fn new(look: &Look<'_>, running: &[TaskIx]) -> Masks {
        let graph = look.graph;
        let mut masks = Masks {
            node: vec![0; graph.nodes.len()],
            bit: vec![0; look.class.len()],
            all: 0,
        };
        // More than 64 running tasks would need more than 64 actors; keep the first 64.
        for (i, &r) in running.iter().take(64).enumerate() {
            let bit = 1u64 << i;
            masks.bit[r] = bit;
            masks.all |= bit;
            let mut task_seen = vec![false; look.class.len()];
            let mut stack: Vec<NodeIx> = graph.uses[r].clone();
            while let Some(n) = stack.pop() {
                if masks.node[n] & bit != 0 || look.holds[n] || !look.feasible[n] {
                    continue;
                }
                masks.node[n] |= bit;
                match (graph.parent[n], graph.owner[n]) {
                    (Some(p), _) => stack.push(p),
                    (None, Owner::End) => {}
                    (None, Owner::Task(t)) => {
                        if look.class[t] == Class::Open && !task_seen[t] {
                            task_seen[t] = true;
                            stack.extend(&graph.uses[t]);
                        }
                    }
                }
            }
        }
        masks
    }

    /// The choice sets of the ways that use every running task. `Err` carries what was
    /// found when the budget ran out. `relaxed` fixes an OR only where its alternatives
    /// lead to different running tasks.
    fn search(&self, look: &Look<'_>, relaxed: bool) -> Result<Vec<Choices>, Vec<Choices>> {
        let graph = look.graph;
        let mut found: Vec<Choices> = Vec::new();
        let mut stack = vec![Branch {
            agenda: vec![Item::Node(graph.end)],
            choices: Vec::new(),
            expanded: Vec::new(),
            covered: 0,
        }];
        let mut steps = 0;
        while let Some(mut branch) = stack.pop() {
            loop {
                steps += 1;
                if steps > BUDGET {
                    return Err(found);
                }
                let Some(item) = branch.agenda.pop() else {
                    if branch.covered == self.all {
                        let mut choices = branch.choices;
                        choices.sort_unstable();
                        if !found.contains(&choices) {
                            found.push(choices);
                        }
                    }
                    break;
                };
                let n = match item {
                    Item::Task(t) => {
                        if !branch.expanded.contains(&t) {
                            branch.expanded.push(t);
                            branch.agenda.push(Item::Node(graph.roots[t]));
                        }
                        continue;
                    }
                    Item::Node(n) => n,
                };
                let wanted = self.node[n] & !branch.covered;
                if wanted == 0 {
                    continue;
                }
                match &graph.nodes[n] {
                    Node::True => {}
                    Node::Atom(t) => match self.bit[*t] {
                        0 => branch.agenda.push(Item::Task(*t)),
                        bit => branch.covered |= bit,
                    },
                    Node::And(cs) => branch.agenda.extend(cs.iter().map(|&c| Item::Node(c))),
                    Node::Or(cs) => {
                        if let Some(&(_, c)) = branch.choices.iter().find(|(or, _)| *or == n) {
                            branch.agenda.push(Item::Node(c));
                            continue;
                        }
                        let options: Vec<NodeIx> = cs
                            .iter()
                            .copied()
                            .filter(|&c| self.node[c] & wanted != 0)
                            .collect();
                        let alike = options
                            .iter()
                            .all(|&c| self.node[c] & wanted == self.node[options[0]] & wanted);
                        if relaxed && alike {
                            branch.agenda.push(Item::Node(options[0]));
                            continue;
                        }
                        // Explore each alternative that reaches a running task, and last
                        // the case where this OR is only support and the tasks are reached
                        // another way.
                        if !relaxed {
                            stack.push(branch.clone());
                        }
                        for &c in options.iter().skip(1).rev() {
                            let mut other = branch.clone();
                            other.choices.push((n, c));
                            other.agenda.push(Item::Node(c));
                            stack.push(other);
                        }
                        branch.choices.push((n, options[0]));
                        branch.agenda.push(Item::Node(options[0]));
                    }
                }
            }
        }
        Ok(found)
    }
}
