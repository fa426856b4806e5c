"""The docking cell's instruments, composed once by the job from the scenario's sections
(issue 42): each instrument is handed its own table, never the whole scenario."""

from __future__ import annotations

from twin.cell.compose import plunger_geometry
from twin.instruments.suite import DockingInstruments, DockingSections, build_instruments


def sections(s) -> DockingSections:
    """The sections of a docking scenario its instruments read."""
    return DockingSections(igps=s.igps, tracker=s.tracker, plungers=s.plungers,
                           plunger_geometry=plunger_geometry(s.forks, s.plungers), camera=s.camera,
                           encoder_resolution=s.hexapod.encoder_resolution)


def docking_instruments(cell, receivers: tuple[str, ...] | None = None) -> DockingInstruments:
    """The instruments of a docking cell built from `cell.scenario`."""
    return build_instruments(cell, sections(cell.scenario), receivers)
