"""Readable summaries of the reports the jobs and tools write, beside the papers' figures
(`twin.paper`). They format report dicts only: nothing here runs or reads the simulation."""
