"""Jobs: whole runs of the cell that produce a report. The CLI is a thin layer over these."""
