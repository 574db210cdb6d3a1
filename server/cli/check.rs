//! `tandem check FILE`: every problem of a job file, or a summary of a valid job (tasks
//! per actor, final tasks, OR alternatives, equivalent-task groups).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::core::analysis::{self, OrPoint};
use crate::core::graph::{Graph, Node};
use crate::core::job::Job;

#[derive(Args)]
pub(super) struct CheckArgs {
    /// The job file (TOML).
    file: PathBuf,
}

pub(super) fn run(args: &CheckArgs) -> ExitCode {
    match super::load_job(&args.file) {
        Ok(job) => {
            super::emit(&summary(&job));
            ExitCode::SUCCESS
        }
        Err(code) => code,
    }
}

/// The summary of a valid job, as `tandem check` prints it.
pub(super) fn summary(job: &Job) -> String {
    let mut out = format!(
        "\"{}\": valid, {} tasks, {} actors\n",
        job.name,
        job.tasks.len(),
        job.actors.len()
    );
    out += "\nTasks per actor:\n";
    for actor in &job.actors {
        let tasks: Vec<&str> = job
            .tasks
            .iter()
            .filter(|t| t.actor == actor.id)
            .map(|t| t.id.as_str())
            .collect();
        out += &format!(
            "  {} ({}): {} - {}\n",
            actor.id,
            actor.kind.as_str(),
            tasks.len(),
            tasks.join(" ")
        );
    }
    let finals: Vec<&str> = job
        .tasks
        .iter()
        .filter(|t| t.is_final)
        .map(|t| t.id.as_str())
        .collect();
    out += &format!("\nFinal tasks: {}\n", finals.join(" "));

    let ids: Vec<&str> = job.tasks.iter().map(|t| t.id.as_str()).collect();
    let graph = Graph::of_job(job);
    let points: Vec<OrPoint> = analysis::or_points(&graph)
        .into_iter()
        .filter(OrPoint::is_choice)
        .collect();
    let names = |ts: &[usize]| ts.iter().map(|&t| ids[t]).collect::<Vec<_>>().join(" ");

    out += "\nOR alternatives:\n";
    if points.is_empty() {
        out += "  none\n";
    }
    for point in &points {
        let whose = point.task.map_or("the job finishes".to_string(), |t| {
            format!("{} waits", ids[t])
        });
        let formula = formula_text(&graph, &ids, point.node);
        out += &format!("  {whose} for {formula}, one of:\n");
        for alt in point.alternatives.iter().filter(|a| !a.tasks.is_empty()) {
            out += &format!("    - {}\n", names(&alt.tasks));
        }
    }
    out += "\nEquivalent-task groups:\n";
    let groups = analysis::equivalent_groups(&points);
    if groups.is_empty() {
        out += "  none\n";
    }
    for group in groups {
        let alternatives: Vec<String> = group.iter().map(|g| names(g).replace(' ', ", ")).collect();
        out += &format!("  {}\n", alternatives.join(" | "));
    }
    out
}

/// The formula a node stands for, as an engineer would write it.
fn formula_text(graph: &Graph, ids: &[&str], n: usize) -> String {
    let part = |c: usize| {
        let text = formula_text(graph, ids, c);
        if matches!(graph.nodes[c], Node::Or(_) | Node::And(_)) {
            format!("({text})")
        } else {
            text
        }
    };
    match &graph.nodes[n] {
        Node::True => String::new(),
        Node::Atom(t) => ids[*t].to_string(),
        Node::And(cs) => cs.iter().map(|&c| part(c)).collect::<Vec<_>>().join(" & "),
        Node::Or(cs) => cs.iter().map(|&c| part(c)).collect::<Vec<_>>().join(" | "),
    }
}
