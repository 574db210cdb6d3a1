//! The AND/OR structure of a job: its OR points, the tasks that belong to each alternative
//! alone, and the equivalent tasks (the first tasks of competing alternatives, which the
//! level rule of docs/scheduling.md compares).
//!
//! An alternative of an OR owns a task when every route from the OR down to the task goes
//! through that alternative: the alternative dominates the task in the graph read from the
//! OR downwards (formula node -> its parts -> the task an atom names -> its formula).

use super::graph::{Graph, Node, NodeIx, TaskIx};

/// One OR in the job: where it is, and its alternatives.
#[derive(Debug, Clone)]
pub(crate) struct OrPoint {
    pub node: NodeIx,
    /// The task whose precedence holds the OR, or `None` for the choice between finals.
    pub task: Option<TaskIx>,
    pub alternatives: Vec<Alternative>,
}

#[derive(Debug, Clone)]
pub(crate) struct Alternative {
    /// The tasks only this alternative needs, in definition order.
    pub tasks: Vec<TaskIx>,
    /// Its first tasks: those of `tasks` that wait for none of `tasks`.
    pub first: Vec<TaskIx>,
}

impl OrPoint {
    /// True when at least two alternatives own work of their own: a real choice of paths.
    pub(crate) fn is_choice(&self) -> bool {
        self.alternatives
            .iter()
            .filter(|a| !a.first.is_empty())
            .count()
            >= 2
    }
}

/// Every OR of the graph (the end node included when there are several finals), in the
/// order of their nodes.
///
/// A formula's nodes form a tree, so every route from an OR down to a task leaves it
/// through one of its alternatives and never comes back: an alternative owns exactly the
/// tasks it reaches and no other alternative does. What each node reaches is a bit set over
/// the tasks, worked out bottom-up in one pass over the formulas (each task's reach is
/// complete before a formula naming it is read), so a dense job of 2,000 tasks costs a few
/// words per node rather than a walk of the graph per OR.
pub(crate) fn or_points(graph: &Graph) -> Vec<OrPoint> {
    let task_count = graph.roots.len();
    let words = task_count.div_ceil(64);
    // Per task: the tasks its formula reaches, and itself.
    let mut reach = vec![0u64; task_count * words];
    let mut points = Vec::new();
    let formulas = graph.topo.iter().map(|&t| Some(t)).chain([None]);
    let mut below: Vec<u64> = Vec::new();
    for task in formulas {
        let nodes = graph.formula_nodes(task);
        below.clear();
        below.resize(nodes.len() * words, 0);
        // A node comes before its parts, so reading backwards finds them settled.
        for n in nodes.clone().rev() {
            let (mine, parts) = below[(n - nodes.start) * words..].split_at_mut(words);
            match &graph.nodes[n] {
                Node::True => {}
                Node::Atom(t) => {
                    if let Some(r) = reach.get(t * words..(t + 1) * words) {
                        mine.copy_from_slice(r);
                    }
                }
                Node::And(cs) | Node::Or(cs) => {
                    for &c in cs {
                        let at = (c - n - 1) * words;
                        or_into(mine, &parts[at..at + words]);
                    }
                }
            }
        }
        for n in nodes.clone() {
            if let Node::Or(children) = &graph.nodes[n] {
                if children.len() >= 2 {
                    let of = |c: NodeIx| &below[(c - nodes.start) * words..][..words];
                    points.push(or_point(graph, n, children, of));
                }
            }
        }
        if let Some(t) = task {
            let r = &mut reach[t * words..(t + 1) * words];
            r.copy_from_slice(&below[..words]);
            r[t / 64] |= 1 << (t % 64);
        }
    }
    points.sort_by_key(|p| p.node);
    points
}

/// One OR, its alternatives owning what they alone reach.
fn or_point<'a>(
    graph: &Graph,
    n: NodeIx,
    children: &[NodeIx],
    reach: impl Fn(NodeIx) -> &'a [u64],
) -> OrPoint {
    let words = reach(children[0]).len();
    let (mut once, mut twice) = (vec![0u64; words], vec![0u64; words]);
    for &c in children {
        for ((o, t), r) in once.iter_mut().zip(&mut twice).zip(reach(c)) {
            *t |= *o & r;
            *o |= r;
        }
    }
    let mut alternatives: Vec<Alternative> = children
        .iter()
        .map(|&c| {
            let tasks = reach(c)
                .iter()
                .zip(&twice)
                .enumerate()
                .flat_map(|(w, (r, t))| bits(r & !t).map(move |b| w * 64 + b))
                .collect();
            Alternative {
                tasks,
                first: Vec::new(),
            }
        })
        .collect();
    let mut owned = vec![false; graph.roots.len()];
    for alt in &mut alternatives {
        alt.tasks.iter().for_each(|&t| owned[t] = true);
        alt.first = alt
            .tasks
            .iter()
            .copied()
            .filter(|&t| !graph.predecessors(t).iter().any(|&p| owned[p]))
            .collect();
        alt.tasks.iter().for_each(|&t| owned[t] = false);
    }
    OrPoint {
        node: n,
        task: graph.owner_task(n),
        alternatives,
    }
}

fn or_into(into: &mut [u64], from: &[u64]) {
    into.iter_mut().zip(from).for_each(|(i, f)| *i |= f);
}

/// The places of the bits set in a word.
fn bits(mut word: u64) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        (word != 0).then(|| {
            let b = word.trailing_zeros() as usize;
            word &= word - 1;
            b
        })
    })
}

/// Per task, its equivalent tasks: the first tasks of the alternatives competing with one
/// it is a first task of.
pub(crate) fn equivalents(points: &[OrPoint], task_count: usize) -> Vec<Vec<TaskIx>> {
    let mut out = vec![Vec::new(); task_count];
    for point in points.iter().filter(|p| p.is_choice()) {
        for (i, alt) in point.alternatives.iter().enumerate() {
            for &t in &alt.first {
                for (j, other) in point.alternatives.iter().enumerate() {
                    if i != j {
                        for &e in &other.first {
                            if !out[t].contains(&e) {
                                out[t].push(e);
                            }
                        }
                    }
                }
            }
        }
    }
    out
}

/// The distinct groups of equivalent tasks, each a list of alternatives' first tasks.
pub(crate) fn equivalent_groups(points: &[OrPoint]) -> Vec<Vec<Vec<TaskIx>>> {
    let mut groups: Vec<Vec<Vec<TaskIx>>> = Vec::new();
    for point in points.iter().filter(|p| p.is_choice()) {
        let group: Vec<Vec<TaskIx>> = point
            .alternatives
            .iter()
            .filter(|a| !a.first.is_empty())
            .map(|a| a.first.clone())
            .collect();
        if !groups.contains(&group) {
            groups.push(group);
        }
    }
    groups
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::precedence::Formula;

    #[test]
    fn an_alternative_owns_what_it_alone_reaches() {
        // f waits for (a & s) | (b & s); a waits for p; b for q; q for p.
        let f = |text: &str| Formula::parse(text).unwrap();
        let formulas = [f(""), f(""), f("p"), f("p"), f("q"), f("(a & s) | (b & s)")];
        let refs: Vec<&Formula> = formulas.iter().collect();
        let graph = Graph::build(
            &["p", "s", "a", "q", "b", "f"],
            &refs,
            &[false, false, false, false, false, true],
        );
        let points = or_points(&graph);
        assert_eq!(points.len(), 1);
        let owned: Vec<&[TaskIx]> = points[0]
            .alternatives
            .iter()
            .map(|a| &a.tasks[..])
            .collect();
        // s and p are reached both ways; q only through b.
        assert_eq!(owned, [&[2][..], &[3, 4][..]]);
        assert_eq!(points[0].task, Some(5));
        let firsts: Vec<&[TaskIx]> = points[0]
            .alternatives
            .iter()
            .map(|a| &a.first[..])
            .collect();
        assert_eq!(firsts, [&[2][..], &[3][..]]);
    }
}
