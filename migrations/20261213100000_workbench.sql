-- The engineer's workbench: a job version is a draft (editable, its revision counted for
-- optimistic concurrency), released (never changes again; what cells run) or retired.
-- Versions saved before this migration were what cells ran: they count as released.
ALTER TABLE job_versions ADD COLUMN status TEXT NOT NULL DEFAULT 'released'
    CHECK (status IN ('draft', 'released', 'retired'));
ALTER TABLE job_versions ADD COLUMN revision INTEGER NOT NULL DEFAULT 0;
ALTER TABLE job_versions ADD COLUMN released_at INTEGER;
-- A job has at most one draft: the one its page edits.
CREATE UNIQUE INDEX job_versions_one_draft ON job_versions (job_id) WHERE status = 'draft';

-- Every saved revision of a draft, so a refused save can show what the other engineer
-- changed since the refused one was opened.
CREATE TABLE draft_revisions (
    job_version_id INTEGER NOT NULL REFERENCES job_versions(id),
    revision INTEGER NOT NULL,
    source TEXT NOT NULL,
    saved_at INTEGER NOT NULL,
    PRIMARY KEY (job_version_id, revision)
);

-- Which jobs a cell offers on its station screen (their newest released version runs).
CREATE TABLE cell_jobs (
    cell_id INTEGER NOT NULL REFERENCES cells(id),
    job_id INTEGER NOT NULL REFERENCES jobs(id),
    PRIMARY KEY (cell_id, job_id)
);
INSERT INTO cell_jobs (cell_id, job_id) SELECT c.id, j.id FROM cells c, jobs j;

-- The token a robot driver presents to connect as this actor (robots only).
ALTER TABLE cell_actors ADD COLUMN token TEXT;

-- Manual changes of an operator's level go to level_changes, with the rule's (the
-- review migration), so the rule treats them as overrides.
