//! The cost table as a planning instance (docs/planner.md, the instance file), so the
//! planner allocates from it: either the actions in their planned order as a chain (each
//! joins what the ones before built with its own part), or a given AND/OR graph whose
//! actions carry the table's ids; each agent's cost its cost in the table, `null` where
//! infinite. Meant for the `total` objective, the sum of the costs. The effort index in the
//! table was worked out along the table's own allocation, so the fatigue the planner sees
//! is that of the cheapest-first order.

use std::collections::BTreeMap;

use super::cost::Table;
use crate::planner::instance::{ActionSpec, Instance, NodeSpec};

/// The part every chain starts from: the fixture, or the first piece on it.
const BASE: &str = "base";

pub(crate) fn instance(table: &Table) -> Instance {
    let mut nodes = vec![NodeSpec {
        id: BASE.into(),
        parts: vec![BASE.into()],
    }];
    let mut actions = Vec::with_capacity(table.rows.len());
    let mut built = BASE.to_string();
    let mut parts = vec![BASE.to_string()];
    for row in &table.rows {
        let part = format!("part:{}", row.action);
        let after = format!("after:{}", row.action);
        parts.push(part.clone());
        nodes.push(NodeSpec {
            id: part.clone(),
            parts: vec![part.clone()],
        });
        nodes.push(NodeSpec {
            id: after.clone(),
            parts: parts.clone(),
        });
        let cost: BTreeMap<String, Option<f64>> = table
            .agents
            .iter()
            .zip(&row.entries)
            .map(|(agent, entry)| (agent.clone(), finite(entry.cost)))
            .collect();
        actions.push(ActionSpec {
            id: row.action.clone(),
            output: after.clone(),
            inputs: vec![built, part],
            cost,
            handover: BTreeMap::new(),
        });
        built = after;
    }
    Instance {
        agents: table.agents.clone(),
        nodes,
        root: built,
        actions,
        release: BTreeMap::new(),
    }
}

/// An instance's AND/OR graph (an assembly's, a FlexHRC import, a stored job's) with its
/// costs replaced by the table's: each action by the table's action of the same id, each
/// agent by the file's agent of the same id. Hand-overs and release times are kept.
pub(crate) fn costed(table: &Table, mut instance: Instance) -> Result<Instance, String> {
    let column = |agent: &str| table.agents.iter().position(|a| a == agent);
    if let Some(agent) = instance.agents.iter().find(|a| column(a).is_none()) {
        return Err(format!(
            "agent {agent} of the instance is not an [[agent]] of the capability file"
        ));
    }
    for action in &mut instance.actions {
        let row = table
            .rows
            .iter()
            .find(|r| r.action == action.id)
            .ok_or_else(|| {
                format!(
                    "action {} of the instance is not an [[action]] of the capability file",
                    action.id
                )
            })?;
        action.cost = instance
            .agents
            .iter()
            .filter_map(|agent| {
                let cost = row.entries[column(agent)?].cost;
                Some((agent.clone(), finite(cost)))
            })
            .collect();
    }
    Ok(instance)
}

/// A table cost as an instance writes it: `None` (`null`) for infinite.
fn finite(cost: f64) -> Option<f64> {
    Some(cost).filter(|c| c.is_finite())
}
