"""`twin pod`: the probability of detection of an inspection plan, by simulation (issue 45)."""
