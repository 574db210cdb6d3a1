//! The baseline: the paper's textbook A* (Johannsmeier and Haddadin 2017), kept so the
//! benchmark measures our speed-up against it in the same run. Its heuristic is the least
//! number of remaining steps, ceil(log2(largest remaining subassembly size)), times the
//! least cost of any remaining action; its successors list every agent assignment as its
//! own edge. It owns only these bounds; the searches call them under `Guide::Paper`.

use super::bounds::Bounds;
use super::problem::Problem;

/// Least number of levels of actions needed to build `size` parts when an action joins at
/// most `arity` inputs: ceil(log_arity(size)), the paper's ceil(log2) for binary actions.
pub(crate) fn least_levels(size: usize, arity: usize) -> f64 {
    let mut levels = 0;
    let mut reach = 1;
    while reach < size {
        reach *= arity;
        levels += 1;
    }
    f64::from(levels)
}

/// The paper's bound for a backward step state still to build `todo`; `per_action` is the
/// least cost of an action below each subassembly under the objective.
pub(crate) fn paper_bound(
    problem: &Problem,
    bounds: &Bounds,
    todo: &[u32],
    per_action: &[f64],
) -> f64 {
    // On the paper's model (parts join into their union) ceil(log2(size)) never exceeds
    // the fewest levels of actions; on other graphs (a part may come from nowhere) the
    // fewest levels keep the bound admissible.
    let levels = todo
        .iter()
        .map(|&v| {
            let v = v as usize;
            least_levels(problem.subassemblies[v].parts.len(), bounds.arity).min(bounds.levels[v])
        })
        .fold(0.0, f64::max);
    let least = todo
        .iter()
        .map(|&v| per_action[v as usize])
        .fold(f64::INFINITY, f64::min);
    if todo.is_empty() { 0.0 } else { levels * least }
}

/// The paper's bound for a forward state holding `blocks` separate subassemblies that
/// must still be joined into the root: ceil(log2(blocks)) levels of the least duration.
pub(crate) fn paper_join_bound(problem: &Problem, bounds: &Bounds, blocks: usize) -> f64 {
    let least = bounds.least_duration_below[problem.root];
    if blocks <= 1 {
        0.0
    } else {
        least_levels(blocks, bounds.arity) * least
    }
}
