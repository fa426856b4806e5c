"""Readable summaries of the reports the jobs and tools write, beside the papers' figures
(`twin.kernel.paper`). They format report dicts only: nothing here runs or reads the simulation."""
