//! FlexHRC graphs: every table of the ANDOR library (tests/data/flexhrc, MIT) imports and
//! plans, each hierarchical table with the optimum of its flat twin; and what is wrong
//! with a broken set of files is said with its file and line.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use tandem::planner::flexhrc::{self, FlexError};
use tandem::planner::{Instance, Objective, Options, solve};

use crate::common::cli::tandem;

fn library() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/flexhrc/TableAssembly")
}

/// Imports `file` of folder `dir` as the command line does: subgraphs beside it.
fn import_from(dir: &Path, file: &str) -> Result<Instance, FlexError> {
    let read = |name: &str| std::fs::read_to_string(dir.join(name)).map_err(|e| e.to_string());
    flexhrc::import(file, &read)
}

/// Imports `file` from texts in memory (name -> text).
fn import_texts(file: &str, texts: &[(&str, &str)]) -> Result<Instance, FlexError> {
    let texts: HashMap<&str, &str> = texts.iter().copied().collect();
    let read = |name: &str| {
        texts
            .get(name)
            .map(|t| t.to_string())
            .ok_or_else(|| format!("cannot read {name}: no such file"))
    };
    flexhrc::import(file, &read)
}

fn optimum(instance: &Instance) -> (f64, usize) {
    let problem = instance.validate().expect("an imported instance is valid");
    // Parts add up (a pose of the plate is a part of its own): the planner's tree bounds apply.
    assert!(problem.tree_like, "{}", instance.to_json());
    let outcome = solve(&problem, Objective::Total, Options::default());
    assert!(outcome.optimal);
    assert_eq!(outcome.plan.check(&problem, Objective::Total), Ok(()));
    (outcome.cost.expect("a plan"), outcome.plan.entries.len())
}

#[test]
fn every_table_of_the_library_plans_hierarchical_with_the_optimum_of_its_flat_twin() {
    for legs in 1..=10 {
        let dir = library().join(format!("{legs}Leg"));
        let flat = import_from(&dir, "TableAssembly.txt").expect("the flat table imports");
        let nested = import_from(&dir, "TableAssembly_hierarchical.txt")
            .expect("the hierarchical table imports");
        let (flat_cost, flat_steps) = optimum(&flat);
        let (nested_cost, nested_steps) = optimum(&nested);
        // Worked out by hand from the files: the plate's pose (1), each leg screwed on at
        // once (h2 and its like, 1 each), the table's final pose (1).
        assert_eq!(flat_cost, legs as f64 + 2.0, "{legs} legs, flat");
        assert_eq!(nested_cost, flat_cost, "{legs} legs, hierarchical");
        assert_eq!(nested_steps, flat_steps, "{legs} legs: one action per leg");
        // The subgraph is spliced in once per leg, each copy under its own hyper-arc.
        assert_eq!(nested.actions.len(), 2 + 5 * legs, "{legs} legs");
        assert!(
            nested
                .nodes
                .iter()
                .any(|n| n.id == format!("h{legs}/Leg_middlePose"))
        );
    }
}

/// A top-level graph whose one hyper-arc `join` builds R from A and B with subgraph `sub`.
const TOP: &str = "top 3 R\nR 0\nA 0\nB 0\njoin 2 R 1 sub\nA\nB\n";

#[test]
fn a_subgraph_is_opened_as_its_name_plus_txt_from_the_top_level_folder() {
    // The nested name holds a folder, taken from the top-level file's folder, not the
    // folder of the file that names it.
    let top = "top 3 R\nR 0\nA 0\nB 0\njoin 2 R 1 Parts/Half\nA\nB\n";
    let half = "half 3 H\nH 0\nX 0\nY 0\nh1 2 H 1 Parts/Screw\nX\nY\n";
    let screw = "screw 3 S\nS 0\nP 0\nQ 0\ns1 2 S 3 -\nP\nQ\n";
    let instance = import_texts(
        "top.txt",
        &[
            ("top.txt", top),
            ("Parts/Half.txt", half),
            ("Parts/Screw.txt", screw),
        ],
    )
    .expect("imports");
    // Only the innermost arc does work: the others stand for their subgraphs.
    assert_eq!(optimum(&instance), (3.0, 1));
    let action = &instance.actions[0];
    assert_eq!(
        (action.id.as_str(), action.output.as_str(), &action.inputs),
        ("join/h1/s1", "R", &vec!["A".to_string(), "B".to_string()])
    );
}

#[test]
fn a_missing_subgraph_is_named_at_the_line_of_its_hyper_arc() {
    let err = import_texts("top.txt", &[("top.txt", TOP)]).expect_err("refused");
    assert_eq!((err.file.as_str(), err.line), ("top.txt", 5));
    assert!(
        err.to_string().starts_with(
            r#"top.txt:5: hyper-arc "join" names subgraph "sub", but cannot read sub.txt"#
        ),
        "{err}"
    );
}

#[test]
fn a_cycle_of_subgraph_files_is_refused_naming_the_files() {
    let sub = "sub 3 S\nS 0\nX 0\nY 0\ninner 2 S 1 deeper\nX\nY\n";
    let deeper = "deeper 3 D\nD 0\nP 0\nQ 0\nback 2 D 1 sub\nP\nQ\n";
    let err = import_texts(
        "top.txt",
        &[("top.txt", TOP), ("sub.txt", sub), ("deeper.txt", deeper)],
    )
    .expect_err("refused");
    assert_eq!(
        err.to_string(),
        r#"deeper.txt:5: hyper-arc "back" names subgraph "sub", which includes itself: sub.txt -> deeper.txt -> sub.txt"#
    );
    let selfish = "top 3 R\nR 0\nA 0\nB 0\nagain 2 R 1 top\nA\nB\n";
    let err = import_texts("top.txt", &[("top.txt", selfish)]).expect_err("refused");
    assert!(err.to_string().contains("top.txt -> top.txt"), "{err}");
}

#[test]
fn nesting_deeper_than_the_bound_is_refused_by_name() {
    // level0 names level1, which names level2, ...: no cycle, only depth.
    let files: Vec<(String, String)> = (0..=flexhrc::MAX_DEPTH)
        .map(|k| {
            let text = format!("l{k} 3 R\nR 0\nA 0\nB 0\nx{k} 2 R 1 level{}\nA\nB\n", k + 1);
            (format!("level{k}.txt"), text)
        })
        .collect();
    let texts: Vec<(&str, &str)> = files
        .iter()
        .map(|(n, t)| (n.as_str(), t.as_str()))
        .collect();
    let err = import_texts("level0.txt", &texts).expect_err("refused");
    let last = flexhrc::MAX_DEPTH - 1;
    assert_eq!(
        err.to_string(),
        format!(
            "level{last}.txt:5: hyper-arc \"x{last}\" names subgraph \"level{}\", nesting subgraph files more than {} deep",
            last + 1,
            flexhrc::MAX_DEPTH
        )
    );
}

#[test]
fn a_malformed_line_in_a_subgraph_is_named_in_that_file() {
    let sub = "sub 3 S\nS 0\nX zero\nY 0\n";
    let err = import_texts("top.txt", &[("top.txt", TOP), ("sub.txt", sub)]).expect_err("refused");
    assert_eq!(
        err.to_string(),
        r#"sub.txt:3: node cost "zero" is not a number"#
    );
    let sub = "sub 3 S\nS 0\nX 0\nY 0\ns1 2 S 1\nX\nY\n";
    let err = import_texts("top.txt", &[("top.txt", TOP), ("sub.txt", sub)]).expect_err("refused");
    assert_eq!((err.file.as_str(), err.line), ("sub.txt", 5));
    assert!(err.message.contains("a hyper-arc line must be"), "{err}");
    let sub = "sub 3 S\nS 0\nX 0\nY 0\ns1 2 S 1 -\nX\n";
    let err = import_texts("top.txt", &[("top.txt", TOP), ("sub.txt", sub)]).expect_err("refused");
    assert_eq!(
        err.to_string(),
        "sub.txt:7: the file ends where a child name was expected"
    );
}

#[test]
fn a_subgraph_whose_leaves_do_not_match_the_children_is_refused_at_the_hyper_arc() {
    let sub = "sub 4 S\nS 0\nX 0\nY 0\nZ 0\ns1 3 S 1 -\nX\nY\nZ\n";
    let err = import_texts("top.txt", &[("top.txt", TOP), ("sub.txt", sub)]).expect_err("refused");
    assert_eq!(
        err.to_string(),
        r#"top.txt:5: hyper-arc "join" has 2 children (A, B) but its subgraph "sub" has 3 leaves (X, Y, Z)"#
    );
    let idle = "sub 3 S\nS 0\nX 0\nY 0\n";
    let err = import_texts("top.txt", &[("top.txt", TOP), ("sub.txt", idle)]).expect_err("refused");
    assert!(
        err.to_string()
            .contains("whose root \"S\" no hyper-arc builds"),
        "{err}"
    );
}

#[test]
fn a_subgraph_named_by_many_hyper_arcs_is_spliced_once_for_each() {
    // The library's shape: one generic subgraph, leaves named apart from the children and
    // matched in the order listed.
    let top = "top 5 R\nR 0\nM 0\nA 0\nB 0\nC 0\nfirst 2 M 1 pair\nA\nB\nsecond 2 R 1 pair\nM\nC\n";
    let pair = "pair 4 Out\nOut 0\nLeft 0\nMid 0\nRight 0\nslow 2 Out 5 -\nLeft\nRight\nhalf 2 Mid 1 -\nLeft\nRight\nrest 1 Out 1 -\nMid\n";
    let instance =
        import_texts("top.txt", &[("top.txt", top), ("pair.txt", pair)]).expect("imports");
    assert_eq!(optimum(&instance), (4.0, 4));
    let made: Vec<(&str, &str)> = instance
        .actions
        .iter()
        .map(|a| (a.id.as_str(), a.output.as_str()))
        .collect();
    assert!(made.contains(&("first/rest", "M")) && made.contains(&("second/half", "second/Mid")));
}

#[test]
fn the_command_line_imports_a_hierarchical_table_and_plans_it() {
    let top = library().join("10Leg/TableAssembly_hierarchical.txt");
    let (code, json, err) = tandem(&["plan", "import-flexhrc", &top.to_string_lossy()]);
    assert_eq!(code, 0, "{err}");
    let file = std::env::temp_dir().join(format!("tandem-flexhrc-{}.json", std::process::id()));
    std::fs::write(&file, json).expect("written");
    let (code, out, err) = tandem(&["plan", &file.to_string_lossy(), "--objective", "total"]);
    let _ = std::fs::remove_file(&file);
    assert_eq!(code, 0, "{err}");
    let answer: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    assert_eq!(answer["cost"].as_f64(), Some(12.0));
    assert_eq!(answer["plan"].as_array().map(Vec::len), Some(12));
}
