//! Minimal ways of finishing (docs/scheduling.md, ways of finishing): redundant alternatives, implied
//! alternatives, duplicated alternatives and dead-end tasks are never dispatched; the level
//! rule compares the first tasks of competing minimal ways; discards do not flap; and
//! `tandem check` warns about each of them with its place. Every job here has an operator
//! `op` and a robot `arm`.

use crate::common::cli::tandem;
use tandem::core::jobfile;
use tandem::core::sim::{self, Ending, Outcome, Scenario, What};

/// A job of the tasks given as TOML, with the two actors.
fn job_text(tasks: &str) -> String {
    format!(
        "name = \"minimal ways\"\n\
         [[actors]]\nid = \"op\"\nkind = \"human\"\n\
         [[actors]]\nid = \"arm\"\nkind = \"robot\"\n{tasks}"
    )
}

fn simulate(tasks: &str, level: u32) -> Outcome {
    let job = jobfile::read(&job_text(tasks)).expect("a valid job");
    let outcome = sim::simulate(
        &job,
        &Scenario {
            level,
            ..Scenario::default()
        },
    )
    .expect("simulates");
    assert_eq!(outcome.ending, Ending::Finished, "{:?}", outcome.trace);
    outcome
}

/// (time, task, actor) of every dispatch.
fn dispatches(outcome: &Outcome) -> Vec<(f64, String, String)> {
    outcome
        .trace
        .iter()
        .filter_map(|e| match &e.what {
            What::Dispatch { task, actor } => Some((e.t, task.clone(), actor.clone())),
            _ => None,
        })
        .collect()
}

fn dispatched(outcome: &Outcome) -> Vec<String> {
    dispatches(outcome).into_iter().map(|(_, t, _)| t).collect()
}

fn started(outcome: &Outcome, task: &str) -> f64 {
    dispatches(outcome)
        .into_iter()
        .find(|(_, t, _)| t == task)
        .unwrap_or_else(|| panic!("{task} was never dispatched: {:?}", outcome.trace))
        .0
}

const REDUNDANT: &str = r#"
[[tasks]]
id = "k3"
description = "Fit the spacer"
actor = "op"
duration = 9.0
[[tasks]]
id = "k5"
description = "Place the plate"
actor = "arm"
duration = 2.0
robot = { skill = "place" }
[[tasks]]
id = "k6"
description = "Screw the plate"
actor = "arm"
precedence = "(k5 & k3) | k5"
final = true
duration = 3.0
robot = { skill = "screw" }
"#;

#[test]
fn a_redundant_alternative_is_never_dispatched_and_nothing_waits_for_it() {
    let outcome = simulate(REDUNDANT, 1);
    assert!(
        !dispatched(&outcome).contains(&"k3".to_string()),
        "{:?}",
        outcome.trace
    );
    // k5 alone lets k6 start: the robot goes on as soon as it has placed the plate.
    assert_eq!(started(&outcome, "k6"), 2.0);
}

const IMPLIED: &str = r#"
[[tasks]]
id = "k6"
description = "Press the bearing"
actor = "arm"
duration = 5.0
robot = { skill = "press" }
[[tasks]]
id = "k8"
description = "Grease the shaft"
actor = "op"
duration = 9.0
[[tasks]]
id = "k10"
description = "Check the greased bearing"
actor = "op"
precedence = "k8 & k6"
duration = 2.0
[[tasks]]
id = "k11"
description = "Close the housing"
actor = "op"
precedence = "k10 | k6"
final = true
duration = 3.0
"#;

#[test]
fn an_alternative_implied_by_another_through_the_graph_is_never_dispatched() {
    let outcome = simulate(IMPLIED, 1);
    let tasks = dispatched(&outcome);
    // Every way through k10 contains k6, so k6 alone finishes k11: k8 would be 9 s for nothing.
    assert_eq!(tasks, ["k6", "k11"], "{:?}", outcome.trace);
    assert_eq!(started(&outcome, "k11"), 5.0);
}

/// The same alternative written twice is one alternative: the level rule sees the choice
/// between it and `k9`, and gives the expert the merged task.
const DUPLICATED: &str = r#"
[[tasks]]
id = "k0"
description = "Wire one by one"
actor = "op"
duration = 8.0
[[tasks]]
id = "a"
description = "Fit the left clip"
actor = "op"
duration = 2.0
[[tasks]]
id = "b"
description = "Fit the right clip"
actor = "op"
duration = 2.0
[[tasks]]
id = "k9"
description = "Wire all at once"
actor = "op"
level = 2
duration = 4.0
[[tasks]]
id = "k12"
description = "Clip the cover"
actor = "op"
level = 2
duration = 1.0
[[tasks]]
id = "done"
description = "Confirm"
actor = "op"
precedence = "(k0 | k0 | k9) & ((a & b) | (a & b) | k12)"
final = true
duration = 1.0
"#;

#[test]
fn a_duplicated_alternative_is_one_alternative_and_the_expert_gets_the_merged_task() {
    let outcome = simulate(DUPLICATED, 2);
    let tasks = dispatched(&outcome);
    assert_eq!(tasks, ["k9", "k12", "done"], "{:?}", outcome.trace);
    // The novice gets the step-by-step tasks.
    let novice = simulate(DUPLICATED, 1);
    assert_eq!(dispatched(&novice), ["k0", "a", "b", "done"]);
}

/// `k2` and `k4` lead nowhere; `k7` and `k8` lead only to an alternative of `k5` that is
/// never needed.
const DEAD_END: &str = r#"
[[tasks]]
id = "k1"
description = "Place the casing"
actor = "op"
duration = 2.0
[[tasks]]
id = "k2"
description = "Polish the old fixture"
actor = "arm"
duration = 4.0
robot = { skill = "polish" }
[[tasks]]
id = "k4"
description = "Inspect the polish"
actor = "op"
precedence = "k2"
duration = 1.0
[[tasks]]
id = "k7"
description = "Warm the glue"
actor = "arm"
duration = 3.0
robot = { skill = "warm" }
[[tasks]]
id = "k8"
description = "Glue the label"
actor = "op"
precedence = "k7"
duration = 2.0
[[tasks]]
id = "k5"
description = "Close the casing"
actor = "op"
precedence = "k1 | (k1 & k8)"
final = true
duration = 1.0
"#;

#[test]
fn a_task_that_leads_to_no_final_task_is_never_dispatched() {
    let outcome = simulate(DEAD_END, 1);
    assert_eq!(dispatched(&outcome), ["k1", "k5"], "{:?}", outcome.trace);
}

/// `k11` (level 3) and `k2` (level 2) are the first tasks of the two minimal ways once `k1`
/// is done: `{k11, k12}` and `{k2, k3, k12}`. The way through `k3` to `k11` is not
/// minimal: `k3` alone finishes `k12`.
const LEVELS: &str = r#"
[[tasks]]
id = "k1"
description = "Present the part"
actor = "arm"
duration = 3.0
robot = { skill = "present" }
[[tasks]]
id = "k2"
description = "Mark the holes"
actor = "op"
precedence = "k1"
level = 2
duration = 4.0
[[tasks]]
id = "k3"
description = "Drill the marked holes"
actor = "op"
precedence = "k2 & k1"
level = 2
duration = 6.0
[[tasks]]
id = "k11"
description = "Drill freehand"
actor = "op"
precedence = "k3 | k1"
level = 3
duration = 5.0
[[tasks]]
id = "k12"
description = "Deburr"
actor = "op"
precedence = "k11 | k3"
final = true
duration = 1.0
"#;

#[test]
fn the_level_rule_compares_the_first_tasks_of_competing_minimal_ways() {
    let expert = simulate(LEVELS, 3);
    assert_eq!(
        dispatched(&expert),
        ["k1", "k11", "k12"],
        "{:?}",
        expert.trace
    );
    let level_two = simulate(LEVELS, 2);
    assert_eq!(dispatched(&level_two), ["k1", "k2", "k3", "k12"]);
}

/// Found by the property tests: `k2` is redundant in `k3`'s formula (the AND needs `k0`
/// anyway), so dispatching `k0` leaves `k2` and `k7` to a way of their own, which goes.
const FLAPPING: &str = r#"
[[tasks]]
id = "k0"
description = "Pick the bracket"
actor = "arm"
duration = 1.0
robot = { skill = "pick" }
[[tasks]]
id = "k1"
description = "Pick the screws"
actor = "arm"
duration = 4.0
robot = { skill = "pick" }
[[tasks]]
id = "k2"
description = "Hand over the bracket"
actor = "op"
duration = 2.0
[[tasks]]
id = "k3"
description = "Mount the bracket"
actor = "arm"
precedence = "k1 & k0 & (k2 | k0)"
final = true
duration = 5.0
robot = { skill = "mount" }
[[tasks]]
id = "k7"
description = "Mount the bracket by hand"
actor = "op"
precedence = "k2"
final = true
duration = 4.0
"#;

#[test]
fn a_discarded_task_is_not_reinstated_and_discarded_again_without_a_cause() {
    let outcome = simulate(FLAPPING, 1);
    let changes: Vec<(f64, &What)> = outcome
        .trace
        .iter()
        .filter(|e| matches!(&e.what, What::Discard { tasks } | What::Reinstate { tasks } if tasks.contains(&"k7".to_string())))
        .map(|e| (e.t, &e.what))
        .collect();
    assert_eq!(
        changes.len(),
        1,
        "k7 discarded once and for all: {changes:?}"
    );
    assert!(matches!(changes[0].1, What::Discard { .. }));
    assert_eq!(
        dispatched(&outcome),
        ["k0", "k1", "k3"],
        "{:?}",
        outcome.trace
    );
}

// ---- the check warns ----

/// 1-based line and column of `token` inside the first `written` in `text`.
fn place(text: &str, written: &str, token: &str) -> (usize, usize) {
    let at = text.find(written).expect("written") + written.find(token).expect("token");
    jobfile::line_column(text, at)
}

#[test]
fn the_check_warns_about_each_alternative_never_needed_and_each_dead_end_with_its_place() {
    let text = job_text(&format!("{REDUNDANT}{}", IMPLIED.replace("k6", "k7")));
    let mut file = tempfile::NamedTempFile::new().expect("a temp file");
    std::io::Write::write_all(&mut file, text.as_bytes()).expect("written");
    let path = file.path().to_string_lossy().to_string();
    let (code, stdout, stderr) = tandem(&["check", &path]);
    assert_eq!(code, 0, "warnings do not make a job invalid: {stderr}");
    assert!(stdout.contains("valid"), "{stdout}");
    let (line, column) = place(&text, "\"(k5 & k3) | k5", "k5");
    assert!(
        stderr.contains(&format!(
            "{path}:{line}:{column}: warning: k6: precedence: the alternative (k5 & k3) is never needed: k5 alone suffices"
        )),
        "{stderr}"
    );
    let (line, column) = place(&text, "precedence = \"k10 | k7", "k10");
    assert!(
        stderr.contains(&format!(
            "{path}:{line}:{column}: warning: k11: precedence: the alternative k10 is never needed: k7 alone suffices, since every way to k10 passes through k7"
        )),
        "{stderr}"
    );
    let (line, column) = place(&text, "id = \"k8", "\"");
    assert!(
        stderr.contains(&format!(
            "{path}:{line}:{column}: warning: k8: leads to no final task"
        )),
        "{stderr}"
    );
    for dead in ["k3", "k10"] {
        assert!(
            stderr.contains(&format!("warning: {dead}: leads to no final task")),
            "{dead}: {stderr}"
        );
    }
    assert_eq!(stderr.matches("warning:").count(), 5, "{stderr}");
}
