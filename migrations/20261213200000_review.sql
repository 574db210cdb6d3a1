-- Supervisor review: the audit trail of every change of an operator's level for a job,
-- made by the expertise rule ('rule') or by hand (the supervisor's name).

CREATE TABLE level_changes (
    id INTEGER PRIMARY KEY,
    operator_id INTEGER NOT NULL REFERENCES operators(id),
    job_id INTEGER NOT NULL REFERENCES jobs(id),
    old_level INTEGER NOT NULL,
    new_level INTEGER NOT NULL CHECK (new_level >= 1),
    reason TEXT NOT NULL,
    -- JSON: the runs the change rests on and the figures, e.g. {"runs": [3, 4, 5, 6, 7]}.
    evidence TEXT NOT NULL,
    -- 'rule' for the expertise rule, else the name of the supervisor who made it.
    who TEXT NOT NULL,
    at INTEGER NOT NULL
);

CREATE INDEX level_changes_operator ON level_changes (operator_id, job_id, at);
CREATE INDEX runs_started ON runs (started_at);
