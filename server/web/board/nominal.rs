//! A run's nominal cycle time, for the board's "elapsed against nominal": the job simulated
//! on nominal durations at the run's level with every actor there (as `tandem simulate`
//! does). Worked out once per run, off the async threads under the pages' heavy-work bound,
//! and kept for the server's life (the oldest forgotten past a bound).

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

use crate::core::fluency;
use crate::core::sim::{Scenario, simulate};
use crate::db::Db;
use crate::web::error::WebError;
use crate::web::heavy::Heavy;

/// Runs whose nominal time is kept.
const KEPT: usize = 1_000;

#[derive(Debug, Default)]
pub(crate) struct Nominals {
    /// Run -> its nominal seconds; `None` while being worked out or when it cannot be.
    known: Mutex<BTreeMap<i64, Option<f64>>>,
}

impl Nominals {
    /// The run's nominal seconds if known; `false` in the second place when nobody works
    /// it out yet (the caller should, with [`Nominals::work_out`]).
    pub(crate) fn get(&self, run: i64) -> (Option<f64>, bool) {
        let mut known = self.known.lock().unwrap_or_else(|e| e.into_inner());
        match known.get(&run) {
            Some(seconds) => (*seconds, true),
            None => {
                if known.len() >= KEPT {
                    known.pop_first();
                }
                known.insert(run, None);
                (None, false)
            }
        }
    }

    /// Works out run `run`'s nominal time and keeps it.
    pub(crate) async fn work_out(self: Arc<Self>, db: Db, heavy: Heavy, run: i64) {
        let seconds = match nominal(&db, &heavy, run).await {
            Ok(seconds) => seconds,
            Err(err) => {
                tracing::warn!(run, %err, "the run's nominal time could not be worked out");
                None
            }
        };
        let mut known = self.known.lock().unwrap_or_else(|e| e.into_inner());
        known.insert(run, seconds);
    }
}

async fn nominal(db: &Db, heavy: &Heavy, run: i64) -> Result<Option<f64>, WebError> {
    let Some(row) = db.review_run(run).await? else {
        return Ok(None);
    };
    let Some(job) = db.job_version(row.job_version_id).await? else {
        return Ok(None);
    };
    let setup = row.setup();
    let scenario = Scenario {
        level: setup.level,
        policy: setup.policy,
        ..Scenario::default()
    };
    let seconds = heavy
        .run(move || simulate(&job, &scenario).map(|o| fluency::metrics(&o.executions).makespan))
        .await?;
    Ok(seconds.ok())
}
