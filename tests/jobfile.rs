//! Job files: every validation rule gives its message with the task and the place in the
//! file, all problems are reported at once, and `tandem check` / bad flags behave.

use std::io::Write;

use crate::common::cli::tandem;
use tandem::core::jobfile;
use tandem::core::validate::Problem;

const HEAD: &str = r#"name = "Small"

[[actors]]
id = "operator"
kind = "human"

[[actors]]
id = "panda"
kind = "robot"
"#;

fn task(id: &str, actor: &str, precedence: &str, extra: &str) -> String {
    format!(
        "\n[[tasks]]\nid = \"{id}\"\ndescription = \"Task {id}\"\nactor = \"{actor}\"\nprecedence = \"{precedence}\"\n{extra}"
    )
}

/// A valid three-task job with one change applied to the third task's lines.
fn job(third: &str) -> String {
    format!(
        "{HEAD}{}{}{third}",
        task("A", "operator", "", ""),
        task("B", "panda", "A", "")
    )
}

fn problems(text: &str) -> Vec<Problem> {
    jobfile::read(text).expect_err("the job is invalid")
}

fn only(text: &str) -> Problem {
    let mut all = problems(text);
    assert_eq!(all.len(), 1, "{all:#?}");
    all.remove(0)
}

/// Line and column of the first occurrence of `needle` in `text`, 1-based.
fn place(text: &str, needle: &str) -> (usize, usize) {
    let at = text
        .find(needle)
        .unwrap_or_else(|| panic!("{needle} not in the text"));
    jobfile::line_column(text, at)
}

#[test]
fn a_valid_job_reads_with_its_defaults() {
    let text = job(&task("C", "operator", "B", "final = true\n"));
    let job = jobfile::read(&text).expect("valid");
    let c = job.task("C").expect("C");
    assert_eq!(
        (c.level, c.duration, c.retries, c.is_final),
        (1, 1.0, 1, true)
    );
    assert_eq!(c.instruction_text(), "Task C");
}

#[test]
fn a_repeated_id_names_the_task_and_the_second_place() {
    let text = job(&task("B", "operator", "A", "final = true\n"));
    let p = only(&text);
    assert_eq!(p.task.as_deref(), Some("B"));
    assert!(p.message.contains("used twice"), "{p}");
    assert_eq!(
        p.at.map(|(line, _)| line),
        Some(
            place(
                &text,
                "id = \"B\"\ndescription = \"Task B\"\nactor = \"operator\""
            )
            .0
        )
    );
}

#[test]
fn a_formula_that_does_not_parse_points_at_the_column() {
    let text = job(&task("C", "operator", "B & (A", "final = true\n"));
    let p = only(&text);
    assert_eq!(
        (p.task.as_deref(), p.field),
        (Some("C"), Some("precedence"))
    );
    assert!(p.message.contains("never closed"), "{p}");
    let (line, column) = place(&text, "\"B & (A\"");
    assert_eq!(p.at, Some((line, column + 1 + 4)), "at the '('");
}

#[test]
fn an_unknown_task_in_a_formula_is_named_at_its_column() {
    let text = job(&task("C", "operator", "B | Z9", "final = true\n"));
    let p = only(&text);
    assert_eq!(p.message, "unknown task 'Z9'");
    assert_eq!(p.at, Some(place(&text, "Z9")));
    assert_eq!(
        p.to_string(),
        format!(
            "{}:{}: C: precedence: unknown task 'Z9'",
            p.at.unwrap().0,
            p.at.unwrap().1
        )
    );
}

#[test]
fn a_cycle_names_its_tasks() {
    let text = format!(
        "{HEAD}{}{}{}{}",
        task("A", "operator", "", ""),
        task("B", "operator", "A & D", ""),
        task("C", "operator", "B", ""),
        task("D", "operator", "C", "final = true\n")
    );
    let all = problems(&text);
    let cycle = all
        .iter()
        .find(|p| p.message.contains("cycle"))
        .expect("a cycle problem");
    assert_eq!(cycle.message, "precedence cycle through B, C, D");
    assert_eq!(cycle.task.as_deref(), Some("B"));
    assert_eq!(cycle.involves, ["C", "D"], "the other members, as data");
    let never = all
        .iter()
        .find(|p| p.message.contains("never become ready"))
        .expect("D can never be ready");
    assert_eq!(never.task.as_deref(), Some("D"));
}

#[test]
fn a_job_without_a_final_task_is_refused() {
    let p = only(&job(&task("C", "operator", "B", "")));
    assert!(p.message.starts_with("no task is final"), "{p}");
}

#[test]
fn a_final_task_that_can_never_become_ready_is_refused() {
    let text = format!(
        "{HEAD}{}{}{}",
        task("A", "operator", "B", ""),
        task("B", "operator", "A", ""),
        task("C", "operator", "A | B", "final = true\n")
    );
    let all = problems(&text);
    let never = all
        .iter()
        .find(|p| p.task.as_deref() == Some("C"))
        .expect("C");
    assert!(never.message.contains("can never become ready"), "{never}");
    assert_eq!(never.involves, ["A"], "the task it waits for in vain");
    assert_eq!(never.at.map(|(l, _)| l), Some(place(&text, "\"A | B\"").0));
}

#[test]
fn an_unknown_actor_is_named_with_the_known_ones() {
    let text = job(&task("C", "robby", "B", "final = true\n"));
    let p = only(&text);
    assert_eq!((p.task.as_deref(), p.field), (Some("C"), Some("actor")));
    assert_eq!(
        p.message,
        "unknown actor 'robby' (the job's actors: operator, panda)"
    );
    assert_eq!(p.at, Some(place(&text, "robby")));
}

#[test]
fn a_level_below_1_is_refused() {
    for level in ["0", "-2"] {
        let text = job(&task(
            "C",
            "operator",
            "B",
            &format!("final = true\nlevel = {level}\n"),
        ));
        let p = only(&text);
        assert_eq!((p.task.as_deref(), p.field), (Some("C"), Some("level")));
        assert_eq!(p.message, format!("level {level} is below 1"));
        assert_eq!(p.at, Some(place(&text, &format!("{level}\n"))));
    }
}

#[test]
fn an_unknown_key_is_an_error_not_ignored() {
    let text = job(&task(
        "C",
        "operator",
        "B",
        "final = true\nprecedense = \"A\"\n",
    ));
    let p = only(&text);
    assert!(
        p.message.starts_with("unknown key 'precedense' in a task"),
        "{p}"
    );
    assert_eq!(p.at, Some(place(&text, "precedense")));
}

#[test]
fn a_value_of_the_wrong_type_says_what_was_expected() {
    let all = problems(&job(&task("C", "operator", "B", "final = \"yes\"\n")));
    assert_eq!(all[0].message, "final must be true or false, found string");
    let p = only(&job(&task(
        "C",
        "operator",
        "B",
        "final = true\nduration = \"5s\"\n",
    )));
    assert_eq!(
        p.message,
        "duration must be a number of seconds, found string"
    );
}

#[test]
fn unknown_recovery_templates_and_robot_commands_on_human_tasks_are_refused() {
    let extra =
        "final = true\nrobot = { skill = \"pick\" }\non_failure = { restore = [\"nope\"] }\n";
    let all = problems(&job(&task("C", "operator", "B", extra)));
    let messages: Vec<&str> = all.iter().map(|p| p.message.as_str()).collect();
    assert!(
        messages.contains(&"unknown recovery template 'nope'"),
        "{messages:?}"
    );
    assert!(
        messages.contains(&"a robot command on a task for 'operator', who is human"),
        "{messages:?}"
    );
}

#[test]
fn an_empty_recovery_list_is_refused_at_its_line() {
    for kind in ["restore", "correct"] {
        let extra = format!("final = true\non_failure = {{ {kind} = [] }}\n");
        let text = job(&task("C", "operator", "B", &extra));
        let p = only(&text);
        assert_eq!(
            p.to_string(),
            format!(
                "{}:14: C: on_failure: {kind} = [] names no template; leave {kind} out for the default path",
                place(&text, "on_failure").0
            )
        );
    }
}

#[test]
fn every_problem_is_reported_at_once_in_file_order() {
    let text = format!(
        "{HEAD}{}{}{}",
        task("A", "nobody", "", "level = 0\n"),
        task("B", "operator", "A & Q", ""),
        task("C", "operator", "B |", "")
    );
    let all = problems(&text);
    assert_eq!(all.len(), 5, "{all:#?}");
    let lines: Vec<usize> = all
        .iter()
        .map(|p| p.at.map_or(usize::MAX, |(l, _)| l))
        .collect();
    assert!(lines.windows(2).all(|w| w[0] <= w[1]), "{lines:?}");
}

#[test]
fn a_toml_syntax_error_gives_its_line() {
    let text = format!("{HEAD}\n[[tasks]]\nid = \"A\nactor = \"operator\"\n");
    let p = only(&text);
    assert_eq!(p.at.map(|(l, _)| l), Some(place(&text, "id = \"A").0));
}

#[test]
fn every_example_job_is_valid() {
    let dir = format!("{}/examples", env!("CARGO_MANIFEST_DIR"));
    for entry in std::fs::read_dir(dir).expect("examples") {
        let path = entry.expect("entry").path();
        // Capability files (docs/capabilities.md) sit beside the jobs.
        if path.to_string_lossy().ends_with(".capabilities.toml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).expect("read");
        if let Err(problems) = jobfile::read(&text) {
            panic!("{}: {problems:#?}", path.display());
        }
    }
}

// ---- through the command line ----

#[test]
fn check_summarises_a_valid_job() {
    let (code, stdout, _) = tandem(&["check", "examples/connector-box.toml"]);
    assert_eq!(code, 0);
    assert!(
        stdout.contains("operator (human): 11 - T1 T2 T7 T8 T9 T10 T11 T12 T13 T14 T15"),
        "{stdout}"
    );
    assert!(stdout.contains("panda (robot): 4 - T3 T4 T5 T6"));
    assert!(stdout.contains("Final tasks: T15"));
    assert!(
        stdout.contains("T15 waits for T13 | T14, one of:\n    - T10 T11 T12 T13\n    - T14"),
        "{stdout}"
    );
    assert!(
        stdout.contains("Equivalent-task groups:\n  T3 | T7\n  T10 | T14\n"),
        "{stdout}"
    );
}

#[test]
fn check_shows_the_shared_and_nested_alternatives_of_a_dag() {
    let (code, stdout, _) = tandem(&["check", "examples/gearbox-cover.toml"]);
    assert_eq!(code, 0);
    assert!(
        stdout.contains("K10 waits for K6 | (K8 | K9), one of:\n    - K6\n    - K7 K8 K9"),
        "{stdout}"
    );
    assert!(stdout.contains("  K6 | K7, K9\n"), "{stdout}");
    assert!(
        stdout.contains("  K7 | K9\n"),
        "the nested choice: {stdout}"
    );
}

#[test]
fn check_prints_every_problem_with_file_line_and_column_and_exits_1() {
    let text = format!(
        "{HEAD}{}{}",
        task("A", "nobody", "", ""),
        task("B", "operator", "A & Q", "final = true\n")
    );
    let mut file = tempfile();
    file.1.write_all(text.as_bytes()).expect("write");
    let path = file.0.to_string_lossy().to_string();
    let (code, stdout, stderr) = tandem(&["check", &path]);
    assert_eq!(code, 1);
    assert!(stdout.is_empty());
    let (line, column) = place(&text, "Q\"");
    assert!(
        stderr.contains(&format!(
            "{path}:{line}:{column}: B: precedence: unknown task 'Q'"
        )),
        "{stderr}"
    );
    assert!(
        stderr.contains("A: actor: unknown actor 'nobody'"),
        "{stderr}"
    );
    assert!(stderr.contains("2 problems"), "{stderr}");
}

#[test]
fn a_missing_file_is_a_clear_error() {
    let (code, _, stderr) = tandem(&["check", "no/such/job.toml"]);
    assert_eq!(code, 1);
    assert!(
        stderr.contains("no/such/job.toml: cannot read the job file"),
        "{stderr}"
    );
}

#[test]
fn bad_flags_exit_1_with_a_message() {
    let cases: [(&[&str], &str); 6] = [
        (&["--fail", "T99"], "unknown task 'T99'"),
        (
            &["--fail", "T4:sometimes"],
            "unknown failure kind 'sometimes'",
        ),
        (&["--leave", "panda"], "ACTOR@SECONDS"),
        (&["--without", "robby"], "unknown actor 'robby'"),
        (&["--level", "0"], "--level"),
        (&["--format", "xml"], "xml"),
    ];
    for (flags, expected) in cases {
        let mut args = vec!["simulate", "examples/connector-box.toml"];
        args.extend_from_slice(flags);
        let (code, stdout, stderr) = tandem(&args);
        assert_eq!(code, 1, "{flags:?}");
        assert!(stdout.is_empty(), "{flags:?}");
        assert!(stderr.contains(expected), "{flags:?}: {stderr}");
    }
}

/// A fresh file in the system's temp folder, removed by the OS in time.
fn tempfile() -> (std::path::PathBuf, std::fs::File) {
    let path = std::env::temp_dir().join(format!(
        "tandem-jobfile-{}-{:?}.toml",
        std::process::id(),
        std::thread::current().id()
    ));
    let file = std::fs::File::create(&path).expect("create temp file");
    (path, file)
}

#[test]
fn check_refuses_a_formula_nested_100000_parentheses_deep_by_name_with_its_place() {
    let deep = format!("{}A{}", "(".repeat(100_000), ")".repeat(100_000));
    let text = job(&task("C", "operator", &deep, "final = true\n"));
    let mut file = tempfile();
    file.1.write_all(text.as_bytes()).expect("write");
    let path = file.0.to_string_lossy().to_string();
    let (code, stdout, stderr) = tandem(&["check", &path]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stdout.is_empty());
    let (line, column) = place(&text, &deep);
    let expected = format!(
        "{path}:{line}:{}: C: precedence: parentheses nested deeper than 32 levels (after '{}')",
        column + 32,
        "(".repeat(24)
    );
    assert!(stderr.contains(&expected), "{expected}\n{stderr}");
    assert!(stderr.contains("1 problem;"), "{stderr}");
}

#[test]
fn a_serial_rule_that_is_none_of_the_three_or_a_broken_pattern_is_named_at_its_line() {
    let text = job(&task("C", "operator", "B", "final = true\n")).replacen(
        "name = \"Small\"\n",
        "name = \"Small\"\nserial = \"always\"\nserial_pattern = \"^SN-[\"\n",
        1,
    );
    let found = problems(&text);
    assert_eq!(found.len(), 2, "{found:#?}");
    assert_eq!(found[0].field, Some("serial"));
    assert!(
        found[0]
            .message
            .contains("'always' is none of none, optional, required")
    );
    assert_eq!(found[0].at, Some(place(&text, "\"always\"")));
    assert_eq!(found[1].field, Some("serial_pattern"));
    assert!(
        found[1].message.contains("not a regular expression"),
        "{}",
        found[1].message
    );
    assert_eq!(found[1].at, Some(place(&text, "\"^SN-[\"")));
}
