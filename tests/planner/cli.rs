//! The command line, run as a user would.

use std::path::PathBuf;

use tandem::planner::{Instance, Objective, Options, solve};

use crate::common::cli::tandem;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tandem-planner-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

fn generated(dir: &std::path::Path, family: &str, parts: &str, agents: &str) -> String {
    let (code, json, err) = tandem(&[
        "plan", "generate", "--family", family, "--parts", parts, "--agents", agents, "--seed", "3",
    ]);
    assert_eq!(code, 0, "{err}");
    let file = dir.join(format!("{family}-{parts}.json"));
    std::fs::write(&file, json).expect("written");
    file.to_string_lossy().into_owned()
}

#[test]
fn planning_a_generated_instance_prints_the_answer_object() {
    let dir = scratch("plan");
    let file = generated(&dir, "chain", "5", "2");
    let (code, out, err) = tandem(&["plan", &file, "--objective", "makespan"]);
    assert_eq!(code, 0, "{err}");
    let answer: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    assert!(
        out.starts_with(r#"{"objective":"makespan","cost":"#),
        "{out}"
    );
    assert_eq!(answer["optimal"], true);
    assert!(answer["expanded"].as_u64().is_some() && answer["millis"].as_f64().is_some());
    let plan = answer["plan"].as_array().expect("plan");
    assert_eq!(plan.len(), 4, "a chain of 5 parts takes 4 joins");
    let last_end = plan
        .iter()
        .filter_map(|e| e["end"].as_f64())
        .fold(0.0, f64::max);
    assert_eq!(answer["cost"].as_f64(), Some(last_end));
    for key in ["action", "agent", "start", "end"] {
        assert!(plan[0].get(key).is_some(), "entry lacks {key}");
    }
}

#[test]
fn the_baseline_flag_gives_the_same_cost() {
    let dir = scratch("baseline");
    let file = generated(&dir, "strongly-connected", "5", "2");
    let cost = |extra: &[&str]| {
        let mut args = vec!["plan", file.as_str(), "--objective", "step-max"];
        args.extend(extra);
        let (code, out, err) = tandem(&args);
        assert_eq!(code, 0, "{err}");
        serde_json::from_str::<serde_json::Value>(&out).expect("JSON")["cost"].as_f64()
    };
    assert_eq!(cost(&[]), cost(&["--baseline"]));
}

#[test]
fn a_timeout_prints_the_best_plan_so_far_and_exits_4() {
    let dir = scratch("timeout");
    let file = generated(&dir, "binary", "16", "3");
    let (code, out, _) = tandem(&["plan", &file, "--objective", "step-max", "--timeout", "0"]);
    assert_eq!(code, 4);
    let answer: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    assert_eq!(answer["optimal"], false);
    assert_eq!(
        answer["plan"].as_array().map(Vec::len),
        Some(15),
        "a plan is still printed"
    );
    // With how far above the optimum it may be.
    let (cost, bound) = (answer["cost"].as_f64(), answer["bound"].as_f64());
    let (Some(cost), Some(bound)) = (cost, bound) else {
        panic!("cost and bound in {out}");
    };
    assert!(bound > 0.0 && bound < cost, "{out}");
    assert_eq!(
        answer["gap"].as_f64(),
        Some(((cost - bound) / cost * 1e4).round() / 1e4)
    );
}

#[test]
fn bad_flags_and_bad_files_exit_1_with_a_message() {
    let dir = scratch("bad");
    let file = generated(&dir, "chain", "3", "1");
    let (code, _, err) = tandem(&["plan", &file, "--objective", "fastest"]);
    assert_eq!(code, 1);
    assert!(err.contains("fastest"), "{err}");
    let (code, _, err) = tandem(&["plan", "/nonexistent/job.json", "--objective", "total"]);
    assert_eq!(
        (code, err.contains("/nonexistent/job.json")),
        (1, true),
        "{err}"
    );
    let broken = dir.join("broken.json");
    std::fs::write(
        &broken,
        r#"{"agents":["w"],"nodes":[],"root":"R","actions":[]}"#,
    )
    .expect("written");
    let (code, _, err) = tandem(&["plan", &broken.to_string_lossy(), "--objective", "total"]);
    assert_eq!(
        (code, err.contains(r#"the root "R" is not a known node"#)),
        (1, true),
        "{err}"
    );
    let (code, _, err) = tandem(&["plan", "generate", "--family", "binary", "--parts", "6"]);
    assert_eq!((code, err.contains("power of two")), (1, true), "{err}");
}

#[test]
fn generating_twice_with_one_seed_gives_the_same_instance() {
    let args = [
        "plan",
        "generate",
        "--family",
        "strongly-connected",
        "--parts",
        "4",
        "--agents",
        "3",
        "--seed",
        "9",
    ];
    let (first, second) = (tandem(&args).1, tandem(&args).1);
    assert_eq!(first, second);
    let instance = Instance::from_json(&first).expect("an instance");
    assert_eq!((instance.nodes.len(), instance.actions.len()), (15, 25));
}

#[test]
fn importing_a_flexhrc_graph_with_a_subgraph_gives_a_plannable_instance() {
    let dir = scratch("flexhrc");
    std::fs::write(
        dir.join("table.txt"),
        "table 5 T\nT 1\nL 0\nP 0\nA 2\nB 3\narc1 2 T 4 -\nL\nP\narc2 2 L 5 legs\nA\nB\n",
    )
    .expect("written");
    std::fs::write(
        dir.join("legs.txt"),
        "legs 3 LL\nLL 0\nA 0\nB 1\ns1 2 LL 2 -\nA\nB\n",
    )
    .expect("written");
    let (code, json, err) = tandem(&[
        "plan",
        "import-flexhrc",
        &dir.join("table.txt").to_string_lossy(),
    ]);
    assert_eq!(code, 0, "{err}");
    let instance = Instance::from_json(&json).expect("an instance");
    let problem = instance.validate().expect("valid");
    // arc1 costs 4 + T's 1; arc2 stands for its subgraph legs.txt, whose s1 costs 2 + L's 0.
    assert_eq!(
        solve(&problem, Objective::Total, Options::default()).cost,
        Some(7.0)
    );
}

#[test]
fn a_broken_flexhrc_file_is_refused_naming_the_line() {
    let dir = scratch("flexhrc-bad");
    std::fs::write(dir.join("bad.txt"), "g 2 R\nR 1\nQ\n").expect("written");
    let (code, _, err) = tandem(&[
        "plan",
        "import-flexhrc",
        &dir.join("bad.txt").to_string_lossy(),
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("bad.txt:3:"), "{err}");
    std::fs::write(dir.join("arc.txt"), "g 2 R\nR 1\nQ 0\nx 1 R 2 -\nZ\n").expect("written");
    let (_, _, err) = tandem(&[
        "plan",
        "import-flexhrc",
        &dir.join("arc.txt").to_string_lossy(),
    ]);
    assert!(
        err.contains(r#"arc.txt:5: hyper-arc "x" names unknown node "Z""#),
        "{err}"
    );
}

#[test]
fn a_reader_that_stops_reading_early_is_no_crash() {
    // As in `tandem plan generate ... | head`: the reading end is closed before anything
    // is written, so the write fails with a broken pipe.
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_tandem"))
        .args([
            "plan", "generate", "--family", "chain", "--parts", "8", "--agents", "2", "--seed", "1",
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("tandem runs");
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("tandem ends");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}
