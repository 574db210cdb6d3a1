//! `tandem plan costs`: the capability-aware cost table of the paper's reference case
//! (docs/capabilities.md, the reference case), and the planner allocating from it.

use crate::common::cli::tandem;
use tandem::capability::{ReachCache, file, table};

const REFERENCE: &str = "examples/aluminium-structure.capabilities.toml";

/// Each action's cheapest agent, and which agents' costs are infinite, from the JSON table.
fn allocation(json: &str) -> Vec<(String, String, Vec<String>)> {
    let table: serde_json::Value = serde_json::from_str(json).expect("JSON");
    let agents: Vec<String> = table["agents"]
        .as_array()
        .expect("agents")
        .iter()
        .map(|a| a.as_str().expect("id").to_string())
        .collect();
    table["rows"]
        .as_array()
        .expect("rows")
        .iter()
        .map(|row| {
            let chosen = row["agent"]
                .as_u64()
                .map_or("nobody".into(), |i| agents[i as usize].clone());
            let infinite = row["entries"]
                .as_array()
                .expect("entries")
                .iter()
                .zip(&agents)
                .filter(|(e, _)| e["cost"].is_null())
                .map(|(_, a)| a.clone())
                .collect();
            (
                row["action"].as_str().expect("action").to_string(),
                chosen,
                infinite,
            )
        })
        .collect()
}

#[test]
fn the_reference_case_gets_the_papers_assignment_and_infinities() {
    let (code, out, err) = tandem(&["plan", "costs", REFERENCE, "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let got = allocation(&out);
    let want = [
        ("place-sp", "panda", vec!["operator"]),
        ("place-cj", "panda", vec!["operator"]),
        ("align-cj", "operator", vec!["panda"]),
        ("screw-cj", "operator", vec!["panda"]),
        ("place-lp", "panda", vec!["operator"]),
        ("align-lp", "operator", vec!["panda"]),
        ("hold-cj", "panda", vec![]),
        ("screw-lp", "operator", vec!["panda"]),
    ];
    let want: Vec<(String, String, Vec<String>)> = want
        .into_iter()
        .map(|(a, w, inf)| {
            (
                a.into(),
                w.into(),
                inf.into_iter().map(String::from).collect(),
            )
        })
        .collect();
    assert_eq!(got, want);
    // The hold: both can, the cobot for less (the paper: 0.313 against 0.454).
    let table: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    let hold = &table["rows"][6]["entries"];
    let (cobot, operator) = (hold[0]["cost"].as_f64(), hold[1]["cost"].as_f64());
    assert!(cobot.expect("finite") < operator.expect("finite"));
    for key in ["complexity", "dexterity", "effort"] {
        assert!(hold[1].get(key).is_some(), "each index is shown: {key}");
    }
}

#[test]
fn the_text_table_marks_the_cheapest_agent_of_each_action() {
    let (code, out, err) = tandem(&["plan", "costs", REFERENCE]);
    assert_eq!(code, 0, "{err}");
    let line = out
        .lines()
        .find(|l| l.starts_with("align-cj"))
        .expect("a line per action");
    assert!(
        line.contains(" inf ") && line.ends_with("| operator"),
        "{line}"
    );
    assert_eq!(line.matches('*').count(), 1, "{line}");
}

#[test]
fn the_planner_allocates_from_the_table_as_the_table_does() {
    let (code, instance, err) = tandem(&["plan", "costs", REFERENCE, "--format", "instance"]);
    assert_eq!(code, 0, "{err}");
    let dir = std::env::temp_dir().join(format!("tandem-costs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch folder");
    let file = dir.join("reference.json");
    std::fs::write(&file, instance).expect("written");
    let (code, out, err) = tandem(&["plan", &file.to_string_lossy(), "--objective", "total"]);
    assert_eq!(code, 0, "{err}");
    let answer: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    let plan: Vec<(String, String)> = answer["plan"]
        .as_array()
        .expect("plan")
        .iter()
        .map(|e| {
            (
                e["action"].as_str().expect("action").into(),
                e["agent"].as_str().expect("agent").into(),
            )
        })
        .collect();
    let (_, table, _) = tandem(&["plan", "costs", REFERENCE, "--format", "json"]);
    let by_table: Vec<(String, String)> = allocation(&table)
        .into_iter()
        .map(|(a, w, _)| (a, w))
        .collect();
    assert_eq!(plan, by_table);
}

#[test]
fn a_bad_capability_file_is_refused_naming_the_line() {
    let dir = std::env::temp_dir().join(format!("tandem-costs-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch folder");
    let text = std::fs::read_to_string(REFERENCE).expect("the example");
    let file = dir.join("bad.toml");
    std::fs::write(&file, text.replace("load = 0.865", "load = -0.865")).expect("written");
    let (code, out, err) = tandem(&["plan", "costs", &file.to_string_lossy()]);
    assert_eq!(code, 1);
    assert!(out.is_empty());
    let line = text
        .lines()
        .position(|l| l == "load = 0.865")
        .expect("the long profile")
        + 1;
    assert!(
        err.contains(&format!(
            "bad.toml:{line}:8: place-lp: load: must be 0 or more kilograms"
        )),
        "{err}"
    );
    std::fs::write(
        &file,
        text.replace("model = \"panda\"", "model = \"ur5.urdf\""),
    )
    .expect("written");
    let (code, _, err) = tandem(&["plan", "costs", &file.to_string_lossy()]);
    assert_eq!(code, 1);
    assert!(
        err.contains("panda: model: ur5.urdf is not a built-in model (panda, human-arm)"),
        "{err}"
    );
}

#[test]
fn an_and_or_graph_takes_the_tables_costs_and_the_planner_picks_the_cheaper_way() {
    let dir = std::env::temp_dir().join(format!("tandem-costs-into-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch folder");
    // Two ways to the product: the panda's place-sp (0.40) or the operator's align-cj (1.25).
    let graph = serde_json::json!({
        "agents": ["panda", "operator"],
        "nodes": [
            {"id": "A", "parts": ["A"]}, {"id": "B", "parts": ["B"]},
            {"id": "AB", "parts": ["A", "B"]}
        ],
        "root": "AB",
        "actions": [
            {"id": "align-cj", "output": "AB", "inputs": ["A", "B"], "cost": {"panda": 1, "operator": 1}},
            {"id": "place-sp", "output": "AB", "inputs": ["A", "B"], "cost": {"panda": 9, "operator": 9}}
        ]
    });
    let file = dir.join("graph.json");
    std::fs::write(&file, graph.to_string()).expect("written");
    let file = file.to_string_lossy().into_owned();
    let (code, instance, err) = tandem(&["plan", "costs", REFERENCE, "--into", &file]);
    assert_eq!(code, 0, "{err}");
    let costed: serde_json::Value = serde_json::from_str(&instance).expect("JSON");
    let align = &costed["actions"][0]["cost"];
    assert!(align["panda"].is_null(), "the panda cannot align: {align}");
    assert!(align["operator"].as_f64().expect("finite") > 1.0);
    let costed_file = dir.join("costed.json");
    std::fs::write(&costed_file, &instance).expect("written");
    let (code, out, err) = tandem(&[
        "plan",
        &costed_file.to_string_lossy(),
        "--objective",
        "total",
    ]);
    assert_eq!(code, 0, "{err}");
    let answer: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    assert_eq!(answer["plan"][0]["action"], "place-sp");
    assert_eq!(answer["plan"][0]["agent"], "panda");

    let unknown = graph.to_string().replace("align-cj", "weld");
    let file = dir.join("unknown.json");
    std::fs::write(&file, unknown).expect("written");
    let (code, _, err) = tandem(&[
        "plan",
        "costs",
        REFERENCE,
        "--into",
        &file.to_string_lossy(),
    ]);
    assert_eq!(code, 1);
    assert!(
        err.contains("action weld of the instance is not an [[action]] of the capability file"),
        "{err}"
    );
}

#[test]
fn a_urdf_beside_the_capability_file_is_the_agents_model() {
    let dir = std::env::temp_dir().join(format!("tandem-costs-urdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch folder");
    let text = std::fs::read_to_string(REFERENCE).expect("the example");
    let urdf = std::fs::read_to_string("server/capability/models/panda.urdf").expect("the model");
    std::fs::write(dir.join("cobot.urdf"), &urdf).expect("written");
    let file = dir.join("cell.toml");
    std::fs::write(
        &file,
        text.replace("model = \"panda\"", "model = \"cobot.urdf\""),
    )
    .expect("written");
    let (code, out, err) = tandem(&["plan", "costs", &file.to_string_lossy(), "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let (_, built_in, _) = tandem(&["plan", "costs", REFERENCE, "--format", "json"]);
    assert_eq!(
        out, built_in,
        "the same model from a file gives the same table"
    );

    // A broken model is refused with its line.
    std::fs::write(
        dir.join("cobot.urdf"),
        urdf.replace("<limit lower=\"-1.7628\"", "<limit lower=\"x\""),
    )
    .expect("written");
    let (code, _, err) = tandem(&["plan", "costs", &file.to_string_lossy()]);
    assert_eq!(code, 1);
    assert!(err.contains("panda: model: cobot.urdf: line "), "{err}");
    assert!(
        err.contains("joint panda_joint2: limit lower must be a finite number"),
        "{err}"
    );
}

#[test]
fn the_reference_table_shows_the_figures_the_documentation_gives() {
    let docs = std::fs::read_to_string("docs/capabilities.md").expect("the docs");
    let text = std::fs::read_to_string(REFERENCE).expect("the example");
    let cell = file::read(&text, |name| Err(format!("no model {name}"))).expect("valid");
    let table = table(&cell, &ReachCache::default());
    let shown: Vec<String> = table
        .rows
        .iter()
        .map(|row| {
            let entries: Vec<String> = row
                .entries
                .iter()
                .map(|entry| {
                    let s = entry.shown();
                    let effort = s.effort.unwrap_or_else(|| "-".into());
                    format!("{} / {} / {effort} / {}", s.complexity, s.dexterity, s.cost)
                })
                .collect();
            let agent = row.agent.map_or("nobody", |i| table.agents[i].as_str());
            format!("| {} | {} | {agent} |", row.action, entries.join(" | "))
        })
        .collect();
    // The documentation's rows, without the paper's column.
    let documented: Vec<String> = docs
        .lines()
        .filter(|line| {
            cell.actions
                .iter()
                .any(|a| line.starts_with(&format!("| {} |", a.id)))
        })
        .map(|line| {
            let cut = line.trim_end_matches(" |").rfind(" | ").expect("columns");
            format!("{} |", &line[..cut])
        })
        .collect();
    assert_eq!(shown, documented);
}
