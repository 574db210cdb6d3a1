//! A diff of two jobs as rows side by side (`core::diff`): what changed, its value in the
//! one and in the other; an added or removed task shows its description on the side that
//! has it. The version comparison and a cost table's proposal show it, through
//! `templates/side_by_side.html`.

use crate::core::diff::{Diff, diff};
use crate::core::job::Job;

/// One row: what, its value before, its value after.
pub(crate) struct Row {
    pub what: String,
    pub a: String,
    pub b: String,
}

pub(crate) struct SideBySide {
    /// The columns' headings.
    pub before: String,
    pub after: String,
    pub rows: Vec<Row>,
}

impl SideBySide {
    /// What changed from `before` to `after`, under the headings `headings`.
    pub(crate) fn new(headings: (String, String), before: &Job, after: &Job) -> SideBySide {
        SideBySide {
            before: headings.0,
            after: headings.1,
            rows: rows(before, after, &diff(before, after)),
        }
    }
}

fn rows(before: &Job, after: &Job, diff: &Diff) -> Vec<Row> {
    let described = |job: &Job, id: &str| {
        job.task(id)
            .map(|t| t.description.clone())
            .or_else(|| job.template(id).map(|t| t.description.clone()))
            .unwrap_or_default()
    };
    let mut rows: Vec<Row> = diff
        .job
        .iter()
        .map(|c| Row {
            what: format!("job {}", c.field),
            a: c.before.clone(),
            b: c.after.clone(),
        })
        .collect();
    rows.extend(diff.removed.iter().map(|id| Row {
        what: id.clone(),
        a: described(before, id),
        b: "(not in this version)".into(),
    }));
    rows.extend(diff.added.iter().map(|id| Row {
        what: id.clone(),
        a: "(not in this version)".into(),
        b: described(after, id),
    }));
    for t in &diff.changed {
        rows.extend(t.fields.iter().map(|c| Row {
            what: format!("{} {}", t.id, c.field),
            a: c.before.clone(),
            b: c.after.clone(),
        }));
    }
    rows
}
