//! Precedence formulas and job files as nobody would write them: drawn from the grammar
//! (deep nesting, huge numbers, long ids, odd Unicode) and as raw strings. The formula
//! parser and the job-file reader never panic, refuse nesting past the limit by name, and
//! answer in bounded time on a thread with a quarter of a tokio worker's stack, so deep
//! recursion would abort the test binary and an endless loop fails the case.

use std::sync::mpsc;
use std::time::Duration;

use proptest::prelude::*;
use tandem::core::jobfile;
use tandem::core::precedence::{Formula, MAX_NESTING};

/// Runs `work` on a thread with a 512 KiB stack and waits for it at most 20 s: a guard
/// against a hang, far above what any of these inputs needs.
fn bounded<T: Send + 'static>(work: impl FnOnce() -> T + Send + 'static) -> T {
    let (send, receive) = mpsc::channel();
    std::thread::Builder::new()
        .stack_size(512 * 1024)
        .spawn(move || {
            let _ = send.send(work());
        })
        .expect("a thread");
    receive
        .recv_timeout(Duration::from_secs(20))
        .expect("an answer, without a panic, in bounded time")
}

/// The deepest nesting of parentheses in a text.
fn nesting(text: &str) -> usize {
    let mut depth = 0usize;
    let mut deepest = 0;
    for c in text.chars() {
        match c {
            '(' => {
                depth += 1;
                deepest = deepest.max(depth);
            }
            ')' => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    deepest
}

/// Where the text opens a parenthesis deeper than the limit, if it does.
fn past_the_limit(text: &str) -> Option<usize> {
    let mut depth = 0usize;
    for (at, c) in text.char_indices() {
        match c {
            '(' if depth == MAX_NESTING => return Some(at),
            '(' => depth += 1,
            ')' => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    None
}

/// A task id as the grammar allows, and as it does not: short, long, all digits (a huge
/// number), with the recovery characters, or with characters outside the id set.
fn id() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => "T[0-9]{1,3}",
        1 => "[0-9]{20,60}",
        1 => "[A-Za-z0-9_.:/-]{100,400}",
        1 => "[a-z]{1,3}[éß\u{202e}\u{0}\u{feff}😀]{1,3}",
    ]
}

/// A formula from the grammar, with spaces or none, some parts wrapped in parentheses.
fn formula() -> impl Strategy<Value = String> {
    id().prop_recursive(6, 64, 4, |inner| {
        prop_oneof![
            (inner.clone(), inner.clone(), " ?", " ?")
                .prop_map(|(a, b, s, t)| format!("{a}{s}&{t}{b}")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("{a} | {b}")),
            (inner, 1usize..4).prop_map(|(a, n)| format!("{}{a}{}", "(".repeat(n), ")".repeat(n))),
        ]
    })
}

/// A formula wrapped in up to 3,000 parentheses, some of them never closed.
fn nested() -> impl Strategy<Value = String> {
    (formula(), 0usize..3_000, 0usize..3).prop_map(|(f, depth, unclosed)| {
        format!("{}{f}{}", "(".repeat(depth + unclosed), ")".repeat(depth))
    })
}

/// A job file with the formula as a task's precedence, and numbers as big as TOML allows
/// or bigger.
fn job_file(precedence: &str, level: &str, duration: &str) -> String {
    let quoted = toml_string(precedence);
    format!(
        "name = \"drawn\"\n[[actors]]\nid = \"op\"\nkind = \"human\"\n\
         [[tasks]]\nid = \"T1\"\ndescription = \"first\"\nactor = \"op\"\n\
         [[tasks]]\nid = \"T2\"\ndescription = \"drawn\"\nactor = \"op\"\nfinal = true\n\
         precedence = {quoted}\nlevel = {level}\nduration = {duration}\n"
    )
}

/// `text` as a TOML basic string.
fn toml_string(text: &str) -> String {
    let mut out = String::from("\"");
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => out.push_str(&format!("\\u{:04X}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("1".to_string()),
        "[0-9]{1,40}",
        Just("-9223372036854775808".to_string()),
        Just("1e308".to_string()),
        Just("inf".to_string()),
        Just("nan".to_string()),
    ]
}

proptest! {
    #[test]
    fn a_formula_from_the_grammar_parses_or_is_refused_and_prints_back_the_same(text in formula()) {
        let parsed = bounded({
            let text = text.clone();
            move || Formula::parse(&text)
        });
        if let Ok(f) = parsed {
            prop_assert!(nesting(&text) <= MAX_NESTING);
            let printed = f.to_string();
            prop_assert_eq!(Formula::parse(&printed), Ok(f), "{}", printed);
        }
    }

    #[test]
    fn a_formula_nested_past_the_limit_is_refused_by_name(text in nested()) {
        let parsed = bounded({
            let text = text.clone();
            move || Formula::parse(&text)
        });
        if let Some(limit) = past_the_limit(&text) {
            let err = parsed.expect_err("too deep");
            // Refused at the first parenthesis too many, or at a mistake before it.
            let by_name = err.message == "parentheses nested deeper than 32 levels";
            prop_assert!(
                (by_name && err.offset == limit) || (!by_name && err.offset < limit),
                "{:?} for the limit passed at {}",
                err,
                limit
            );
        }
    }

    #[test]
    fn any_text_as_a_formula_gives_a_formula_or_an_error_with_its_place(text in ".{0,300}|[()&| T0-9]{0,400}") {
        let parsed = bounded({
            let text = text.clone();
            move || Formula::parse(&text)
        });
        if let Err(err) = parsed {
            prop_assert!(err.offset <= text.len());
            prop_assert!(err.before(&text).chars().count() <= 24);
        }
    }

    #[test]
    fn a_job_file_with_any_formula_and_numbers_reads_or_lists_its_problems(
        precedence in prop_oneof![formula(), nested(), ".{0,200}"],
        level in number(),
        duration in number(),
    ) {
        let text = job_file(&precedence, &level, &duration);
        let (read, warnings) = bounded(move || {
            (jobfile::read(&text).map(|_| ()), jobfile::warnings(&text).len())
        });
        if let Err(problems) = read {
            prop_assert!(!problems.is_empty());
            prop_assert!(problems.iter().all(|p| !p.message.is_empty()));
            prop_assert_eq!(warnings, 0, "no warnings for an invalid job");
        }
    }

    #[test]
    fn any_text_as_a_job_file_reads_or_lists_its_problems(
        text in prop_oneof![
            ".{0,400}",
            "(\\[\\[tasks\\]\\]\n|id = \"[a-z]{1,3}\"\n|precedence = \"[()&| a-c]{0,40}\"\n|final = true\n|actor = \"op\"\n|\\[\\[actors\\]\\]\n|kind = \"human\"\n|robot = \\{ skill = \"x\", p = \\[\\[\\[1\\]\\]\\] \\}\n){0,30}",
        ]
    ) {
        let read = bounded(move || {
            let draft = jobfile::read_draft(&text).map(|_| ());
            (jobfile::read(&text).map(|_| ()), draft, jobfile::warnings(&text).len())
        });
        if let (Err(problems), _, _) = read {
            prop_assert!(!problems.is_empty());
        }
    }
}
