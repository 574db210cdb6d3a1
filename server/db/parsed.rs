//! Job versions as read, kept parsed. Reading a stored version's TOML (and compiling its
//! serial rule's pattern) is most of what a run's end costs the cell: the level rule asks
//! for the job's newest release, and the station's page for every job it offers. An entry
//! is used only for the very source it was read from, so a draft saved again (its source
//! changes in place) is read afresh, and nothing has to be told to forget it.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use crate::core::job::Job;

/// Source bytes kept at most; past it the cache starts over (a shop runs a handful of
/// jobs, each far under the 1 MiB a job file may have).
const KEPT_BYTES: usize = 8 << 20;

#[derive(Debug, Default)]
pub(super) struct ParsedJobs {
    kept: Mutex<Kept>,
}

#[derive(Debug, Default)]
struct Kept {
    by_version: HashMap<i64, (String, Arc<Job>)>,
    bytes: usize,
}

impl ParsedJobs {
    /// The job version `id` read from `source`: the kept one if it was read from the same
    /// source, else `read`'s, kept for next time.
    pub(super) fn get_or_read(
        &self,
        id: i64,
        source: String,
        read: impl FnOnce(&str) -> Option<Job>,
    ) -> Option<Arc<Job>> {
        if let Some((kept, job)) = self.lock().by_version.get(&id) {
            if *kept == source {
                return Some(Arc::clone(job));
            }
        }
        let job = Arc::new(read(&source)?);
        let mut kept = self.lock();
        if kept.bytes + source.len() > KEPT_BYTES {
            *kept = Kept::default();
        }
        kept.bytes += source.len();
        if let Some((old, _)) = kept.by_version.insert(id, (source, Arc::clone(&job))) {
            kept.bytes -= old.len();
        }
        Some(job)
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Kept> {
        // Nothing is left half-done under the lock, so a panic elsewhere cannot spoil it.
        self.kept.lock().unwrap_or_else(|e| e.into_inner())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::jobfile;

    const JOB: &str = include_str!("../../examples/connector-box.toml");

    fn read_counting<'c>(count: &'c std::cell::Cell<u32>) -> impl FnOnce(&str) -> Option<Job> + 'c {
        move |s| {
            count.set(count.get() + 1);
            jobfile::read_stored(s).ok()
        }
    }

    #[test]
    fn a_version_is_read_once_while_its_source_stays_the_same() {
        let cache = ParsedJobs::default();
        let reads = std::cell::Cell::new(0);
        let first = cache
            .get_or_read(1, JOB.into(), read_counting(&reads))
            .unwrap();
        let again = cache
            .get_or_read(1, JOB.into(), read_counting(&reads))
            .unwrap();
        assert!(Arc::ptr_eq(&first, &again));
        assert_eq!(reads.get(), 1);
    }

    #[test]
    fn a_draft_saved_again_is_read_afresh() {
        let cache = ParsedJobs::default();
        let reads = std::cell::Cell::new(0);
        cache
            .get_or_read(1, JOB.into(), read_counting(&reads))
            .unwrap();
        let renamed = JOB.replace("Pick and place casing", "Place the casing");
        let job = cache
            .get_or_read(1, renamed, read_counting(&reads))
            .unwrap();
        assert_eq!(job.tasks[1].description, "Place the casing");
        assert_eq!(reads.get(), 2);
    }

    #[test]
    fn a_source_that_does_not_read_is_not_kept() {
        let cache = ParsedJobs::default();
        assert!(
            cache
                .get_or_read(1, "not toml [".into(), |s| jobfile::read_stored(s).ok())
                .is_none()
        );
        assert_eq!(cache.lock().bytes, 0);
    }
}
