"""The studies that run a job many times: Monte Carlo (`montecarlo`), error budgets (`budget`),
layouts proven by simulation (`design`), one trial again (`replay`), where trials run
(`backends`), a study's journal and its progress (ARCHITECTURE.md)."""
