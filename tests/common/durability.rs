//! What a crash must not break, read from the database after the crash loop or the soak:
//! every run finished or able to go on (only a cell's last run may be open), every press a
//! station saw taken is in the log with its outcome, no event and no execution doubled
//! (event numbers run 1, 2, 3, ... without a repeat; a task is logged done at most once per
//! run; an instruction has one execution), and SQLite's integrity check says ok.

use std::collections::{HashMap, HashSet};
use std::fmt;

use tandem::db::Db;
use tandem::db::states::RunOutcome;

use super::station::Press;

/// The counts, and each problem found, named.
#[derive(Debug, Default)]
pub struct Durability {
    pub runs_finished: usize,
    /// Open, and its cell's last run: it goes on when the station does.
    pub runs_open: usize,
    pub runs_aborted: usize,
    pub events: usize,
    pub executions: usize,
    pub confirmations: usize,
    pub integrity: Vec<String>,
    pub problems: Vec<String>,
}

impl Durability {
    /// Reads the runs of `cells` and looks for each press in `accepted`.
    pub async fn read(db: &Db, cells: &[i64], accepted: &[Press]) -> Durability {
        let mut d = Durability::default();
        let mut executions = HashMap::new();
        for &cell in cells {
            let runs = db.runs_of_cell(cell).await.expect("the runs");
            for (n, run) in runs.iter().enumerate() {
                match run.outcome {
                    RunOutcome::Finished => d.runs_finished += 1,
                    RunOutcome::Aborted => d.runs_aborted += 1,
                    RunOutcome::Open if n + 1 == runs.len() => d.runs_open += 1,
                    RunOutcome::Open => d
                        .problems
                        .push(format!("run {} is open behind a later run", run.id)),
                }
                d.log(db, run.id).await;
                for e in db.executions(run.id).await.expect("the executions") {
                    d.executions += 1;
                    let key = (run.id, e.instruction_id.clone());
                    if executions.insert(key, e.outcome).is_some() {
                        let id = e.instruction_id;
                        d.problems
                            .push(format!("run {}: {id} executed twice", run.id));
                    }
                }
            }
        }
        for press in accepted {
            d.confirmations += 1;
            let key = (press.run, press.instruction.clone());
            match executions.get(&key) {
                Some(outcome) if *outcome == press.outcome => {}
                found => d.problems.push(format!(
                    "run {}: the station saw {} taken as {}, the log has {found:?}",
                    press.run, press.instruction, press.outcome
                )),
            }
        }
        d.integrity = db.integrity_check().await.expect("the integrity check");
        if d.integrity != ["ok"] {
            d.problems.push(format!("integrity: {:?}", d.integrity));
        }
        d
    }

    /// One run's event log: numbered without gaps or repeats, each task done once at most.
    async fn log(&mut self, db: &Db, run: i64) {
        let events = db.run_events(run).await.expect("the events");
        let mut done = HashSet::new();
        for (n, e) in events.iter().enumerate() {
            self.events += 1;
            if e.seq != n as i64 + 1 {
                self.problems.push(format!(
                    "run {run}: event {} where {} was due",
                    e.seq,
                    n + 1
                ));
            }
            let event: serde_json::Value = serde_json::from_str(&e.event).expect("an event");
            if event["type"] == "done" && !done.insert(event["task"].to_string()) {
                self.problems
                    .push(format!("run {run}: {} logged done twice", event["task"]));
            }
        }
    }
}

impl fmt::Display for Durability {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "runs finished {}, open (can go on) {}, aborted {}; events {}, executions {}; \
             confirmations checked {}; integrity {}; problems {}",
            self.runs_finished,
            self.runs_open,
            self.runs_aborted,
            self.events,
            self.executions,
            self.confirmations,
            self.integrity.join(" "),
            self.problems.len()
        )?;
        for problem in &self.problems {
            write!(f, "\n  {problem}")?;
        }
        Ok(())
    }
}
