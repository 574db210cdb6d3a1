-- The skills a robot said it has in its hello (docs/protocol.md), as a JSON array of
-- names; NULL until it has said. Releasing a job checks its robot tasks against them
-- (docs/workbench.md).
ALTER TABLE cell_actors ADD COLUMN skills TEXT;
