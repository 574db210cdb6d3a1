-- The cell's policy for picking among ready tasks (scheduling.md section 7): 'paper'
-- (definition order) or 'fastest' (the planner's quickest way to finish).
ALTER TABLE cells ADD COLUMN policy TEXT NOT NULL DEFAULT 'paper'
    CHECK (policy IN ('paper', 'fastest'));

-- What a run was started with, so a replay decides as it did: the policy, and the task
-- times the policy planned with (JSON object task id -> seconds, medians of the cell's
-- logged runs; tasks missing take their nominal duration).
ALTER TABLE runs ADD COLUMN policy TEXT NOT NULL DEFAULT 'paper'
    CHECK (policy IN ('paper', 'fastest'));
ALTER TABLE runs ADD COLUMN timings TEXT NOT NULL DEFAULT '{}';

-- The logged times of a cell's tasks are read by cell and task.
CREATE INDEX runs_cell ON runs (cell_id, job_version_id);
