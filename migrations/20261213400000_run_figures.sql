-- The expertise rule's figures of each run, written when the run ends, in the commit of its
-- last event, so that the rule reads them instead of replaying the run: the failures
-- reported on the operator's tasks and the median of actual / nominal time over the
-- operator's tasks done (0 when none). NULL while a run is open, and for runs that ended
-- before this migration, which the rule replays as it did.
ALTER TABLE runs ADD COLUMN operator_failures INTEGER;
ALTER TABLE runs ADD COLUMN time_ratio REAL;

-- The rule reads an operator's newest ended runs.
CREATE INDEX runs_operator ON runs (operator_id, ended_at);
