"""Jobs: whole runs of a cell that produce a report, and the registry the CLI and the
Monte Carlo study find them in.

A job is one module (or package) implementing `JobModule`, plus one `Job` entry in `JOBS`.
`twin.front.cli` makes a sub-command of every entry and `twin.studies.montecarlo` runs any entry whose module
has `trial`; neither holds a job-specific branch.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
from typing import Protocol

from twin.kernel.errors import ScenarioError


class JobModule(Protocol):
    """What a job module provides. The last four are for studies (`twin montecarlo`); a job
    without `trial` cannot be studied."""

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        """Its command-line arguments after the scenario."""

    def run_cli(self, scenario, args: argparse.Namespace) -> int:
        """Run, write the outputs, print the summary; returns the exit status."""

    def trial(self, scenario, seed: int, redraw: dict | None = None, out=None, record=None, log=None) -> dict:
        """One Monte Carlo trial: a flat row with "status", "reason", "ok" and the metrics
        (`redraw`: some random streams seeded apart, `twin.kernel.seeding.streams`; `out`, `record`:
        its report and recording too, when a trial is run again to be looked at; `log`: its run
        log there, `record.runlog`, where the job writes one — else a `TwinError`)."""

    METRICS: tuple[str, ...]          # the row keys a study summarises (ECDF, p95, stability)
    LOOK_AGAIN: tuple[str, ...]       # the row keys whose worst trial a study names (`twin trial`)
    PAPER_LIMITS: dict[str, float]    # the paper's figure per metric, where it gives one
    WRITES_RUN_LOG: bool              # its trial writes a run log when given one (`record.runlog`)
    OUTCOMES: tuple[str, ...]         # the values of a row's "outcome", in report order (() : none)


@dataclasses.dataclass(frozen=True)
class Source:
    """One switchable error source of a job's cell, for `twin budget`."""
    name: str
    description: str
    off: dict        # dotted scenario key → the value that switches the source off


@dataclasses.dataclass(frozen=True)
class Repeated:
    """A source a run log observes by repetition (`twin calibrate`): the readings of the
    instruments matching `instruments` (a regular expression), repeated at most `gap_s` apart
    with no command between, scatter by the source's white noise alone (what else it holds is
    fixed over the repeats); its stated 1σ is the scenario key `sigma_key` in `unit` [SI], read
    to the scenario's `resolution_key` (none: not quantised). A set of fewer than `min_repeats`
    is a read the procedure broke off, not counted."""
    source: str
    instruments: str
    sigma_key: str
    unit: float
    gap_s: float
    min_repeats: int
    resolution_key: str | None = None


@dataclasses.dataclass(frozen=True)
class Decision:
    """A conformity decision the cell makes from its own readings (`twin capability`): a figure
    that cannot be negative held to an upper limit, accepted when its measured value plus its
    expanded uncertainty is within it (ISO 14253-1). Each is a row key, in mm."""
    name: str
    text: str
    measured: str    # the figure as the cell measures it
    u95: str         # the cell's expanded uncertainty of it (95 %)
    true: str        # the figure, true
    limit: str       # the limit it is held to
    figure: str = ""  # what it decides (decisions of one figure by other instruments share it; "": its name)


@dataclasses.dataclass(frozen=True)
class Job:
    name: str        # the sub-command, `twin NAME SCENARIO …`
    scenario: str    # the scenario schema it runs on (`job = "…"` in the file)
    help: str
    module: str      # the `JobModule`
    sources: str = ""  # its error sources for `twin budget`: SOURCES, STREAMS, METRICS (and for
                       # `twin capability`: DECISIONS, RANDOM)

    def impl(self) -> JobModule:
        return importlib.import_module(self.module)

    def budget(self):
        """The module of its error sources (`twin budget`); None if it has none."""
        return importlib.import_module(self.sources) if self.sources else None

    def load(self, path, overrides: dict | None = None):
        """The scenario at `path` if it is of this job's kind, else one clear line."""
        from twin.scenario import load_scenario

        scenario = load_scenario(path, overrides)
        if scenario.job != self.scenario:
            raise ScenarioError(f"{path}: job = {scenario.job!r}; this command needs job = \"{self.scenario}\"")
        return scenario


JOBS = {j.name: j for j in (
    Job("dock", "dock", "the docking paper's closed-loop fork-lug docking, end to end in physics: "
        "report.json and a rerun recording", "twin.jobs.dock", "twin.jobs.dock.sources"),
    Job("inspect", "inspect", "the gantry paper's AGV-and-gantry surface inspection, end to end in "
        "physics: report.json, points.csv and a rerun recording", "twin.jobs.inspect", "twin.jobs.inspect.sources"),
    Job("measure", "dock", "read every instrument of the docking cell once, truth beside each "
        "reading; camera frames and readings.json into --out", "twin.jobs.measure"),
    Job("hexapod-check", "dock", "drive the loaded hexapod through random poses and compare the true "
        "settled pose with the commanded one", "twin.jobs.hexapod_check"),
)}


def for_scenario(job: str) -> Job:
    """The studyable job that runs scenarios of kind `job` (a scenario names its job)."""
    return JOBS[job]
