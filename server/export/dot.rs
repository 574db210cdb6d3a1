//! The AND/OR graph of a job as Graphviz DOT, for other tools: a box per task (coloured by
//! actor kind, final tasks doubled), and for a task with alternatives a small OR point per
//! alternative, so `dot` draws each alternative as its own bundle of edges.

use std::fmt::Write;

use crate::core::job::{ActorKind, Job};

/// More alternatives than this and a task's precedence is drawn as its single AND of all.
const MAX_ALTERNATIVES: usize = 16;

pub(crate) fn dot(job: &Job) -> String {
    let mut out = format!(
        "digraph {} {{\n  rankdir=LR;\n  node [shape=box, style=\"rounded,filled\", fontname=\"sans-serif\"];\n",
        quote(&job.name)
    );
    for task in &job.tasks {
        let human = job
            .actor(&task.actor)
            .is_some_and(|a| a.kind == ActorKind::Human);
        let fill = if human { "#c6dbef" } else { "#fdd0a2" };
        let periphery = if task.is_final { 2 } else { 1 };
        let label = format!("{}\\n{}\\n({})", task.id, task.description, task.actor);
        let _ = writeln!(
            out,
            "  {} [label={}, fillcolor=\"{fill}\", peripheries={periphery}];",
            quote(&task.id),
            quote(&label)
        );
    }
    for task in &job.tasks {
        let alternatives = task
            .precedence
            .alternatives(MAX_ALTERNATIVES)
            .unwrap_or_else(|| {
                vec![
                    task.precedence
                        .task_ids()
                        .iter()
                        .map(|s| s.to_string())
                        .collect(),
                ]
            });
        let alternatives: Vec<Vec<String>> =
            alternatives.into_iter().filter(|a| !a.is_empty()).collect();
        if alternatives.len() == 1 {
            for p in &alternatives[0] {
                let _ = writeln!(out, "  {} -> {};", quote(p), quote(&task.id));
            }
            continue;
        }
        for (i, members) in alternatives.iter().enumerate() {
            let point = quote(&format!("{}#or{}", task.id, i + 1));
            let _ = writeln!(out, "  {point} [shape=point, width=0.08, label=\"\"];");
            let _ = writeln!(out, "  {point} -> {} [label=\"or\"];", quote(&task.id));
            for p in members {
                let _ = writeln!(out, "  {} -> {point};", quote(p));
            }
        }
    }
    out + "}\n"
}

fn quote(text: &str) -> String {
    format!("\"{}\"", text.replace('\\', "\\\\").replace('"', "\\\""))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::jobfile;

    #[test]
    fn the_reference_job_in_dot_has_every_task_and_its_or_points() {
        let job = jobfile::read(include_str!("../../examples/connector-box.toml")).unwrap();
        let dot = dot(&job);
        assert!(dot.starts_with("digraph \"Connector box\" {"));
        assert_eq!(dot.matches("fillcolor=").count(), 15);
        assert!(dot.contains("\"T6\" -> \"T10#or1\";") && dot.contains("\"T9\" -> \"T10#or2\";"));
        assert!(dot.contains("\"T1\" -> \"T2\";"));
        assert!(dot.contains("peripheries=2"));
    }
}
