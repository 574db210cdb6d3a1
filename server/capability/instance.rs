//! The cost table as a planning instance (planning.md section 3), so the planner allocates
//! from it: the actions in their planned order as a chain (each joins what the ones before
//! built with its own part), each agent's cost its cost in the table, `null` where infinite.
//! Meant for the `total` objective, the sum of the costs. The effort index in the table was
//! worked out along the table's own allocation, so the fatigue the planner sees is that of
//! the cheapest-first order.

use std::collections::BTreeMap;

use super::cost::Table;
use crate::planner::instance::{ActionSpec, Instance, NodeSpec};

/// The part every chain starts from: the fixture, or the first piece on it.
const BASE: &str = "base";

pub fn instance(table: &Table) -> Instance {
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
            .map(|(agent, entry)| (agent.clone(), Some(entry.cost).filter(|c| c.is_finite())))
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
