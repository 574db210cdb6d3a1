//! `tandem plan costs FILE`: the capability-aware cost table of a capability file
//! (docs/capabilities.md), as text for an engineer, as JSON (`null` = infinite), or as a planning
//! instance for the planner to allocate from (a chain of the actions, or `--into` a given
//! AND/OR graph). Exit 0, or 1 for a bad file, every problem named with its line.

use std::path::Path;
use std::process::ExitCode;

use crate::capability::{self, ReachCache, Table, file};
use crate::planner::Instance;

#[derive(Clone, Copy, clap::ValueEnum)]
pub(super) enum Format {
    Table,
    Json,
    /// A planning instance for `tandem plan FILE --objective total`.
    Instance,
}

pub(super) fn run(path: &Path, format: Format, into: Option<&Path>) -> ExitCode {
    let text = match std::fs::read_to_string(path) {
        Ok(text) => text,
        Err(err) => {
            eprintln!("{}: cannot read the capability file: {err}", path.display());
            return ExitCode::from(1);
        }
    };
    // A model that is not built in is a URDF file named relative to the capability file.
    let folder = path.parent().unwrap_or(Path::new("."));
    let load = |name: &str| {
        std::fs::read_to_string(folder.join(name)).map_err(|err| {
            let known = file::built_in_names();
            format!("{name} is not a built-in model ({known}) and cannot be read: {err}")
        })
    };
    let capabilities = match file::read(&text, load) {
        Ok(capabilities) => capabilities,
        Err(problems) => {
            for problem in &problems {
                eprintln!("{}:{problem}", path.display());
            }
            return ExitCode::from(1);
        }
    };
    // The graph is read before the table is worked out, which takes a while.
    let graph = into.map(|path| {
        std::fs::read_to_string(path)
            .map_err(|err| format!("cannot read the instance: {err}"))
            .and_then(|text| Instance::from_json(&text).map_err(|err| err.to_string()))
            .map_err(|message| format!("{}: {message}", path.display()))
    });
    let graph = match graph.transpose() {
        Ok(graph) => graph,
        Err(message) => {
            eprintln!("{message}");
            return ExitCode::from(1);
        }
    };
    let table = capability::table(&capabilities, &ReachCache::default());
    if let (Some(graph), Some(path)) = (graph, into) {
        return match capability::instance::costed(&table, graph) {
            Ok(instance) => {
                super::emit(&format!("{}\n", instance.to_json()));
                ExitCode::SUCCESS
            }
            Err(message) => {
                eprintln!("{}: {message}", path.display());
                ExitCode::from(1)
            }
        };
    }
    match format {
        Format::Json => match serde_json::to_string(&table) {
            Ok(json) => super::emit(&format!("{json}\n")),
            Err(err) => eprintln!("error: cannot write the table: {err}"),
        },
        Format::Table => super::emit(&render(&table)),
        Format::Instance => super::emit(&format!(
            "{}\n",
            capability::instance::instance(&table).to_json()
        )),
    }
    ExitCode::SUCCESS
}

/// One line per action: each agent's T, D, V and cost, the cheapest marked with `*`.
fn render(table: &Table) -> String {
    let mut out = format!("{:<12}", "action");
    for agent in &table.agents {
        out += &format!(" | {agent:<27}");
    }
    out += " | agent\n";
    out += &format!("{:<12}", "");
    for _ in &table.agents {
        out += &format!(" | {:>4} {:>5} {:>6} {:>8}  ", "T", "D", "V", "cost");
    }
    out += " |\n";
    for row in &table.rows {
        out += &format!("{:<12}", row.action);
        for (i, entry) in row.entries.iter().enumerate() {
            let shown = entry.shown();
            let effort = shown.effort.unwrap_or_else(|| "-".into());
            let mark = if row.agent == Some(i) { '*' } else { ' ' };
            out += &format!(
                " | {:>4} {:>5} {effort:>6} {:>8} {mark} ",
                shown.complexity, shown.dexterity, shown.cost
            );
        }
        let agent = row.agent.map_or("nobody can", |i| table.agents[i].as_str());
        out += &format!(" | {agent}\n");
    }
    out
}
