"""`twin calibrate`: the twin learns its cell from the cell's own run logs (issue 43)."""
