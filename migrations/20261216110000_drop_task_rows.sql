-- Each saved version's tasks and recovery templates were also spread into rows of `tasks`
-- and `recovery_templates` "for queries", but nothing ever read them: a job is read again
-- from its version's source, which stays the one copy. They go, with the writes that kept
-- them in step, so a save writes the source alone.
DROP TABLE tasks;
DROP TABLE recovery_templates;
