"""The simulated cells: a scenario composed into a MuJoCo model, with its seed, random
streams and ground truth. `build_cell` is the docking cell (`twin.cell.docking`),
`build_inspection_cell` the inspection cell (`twin.cell.inspection`); both stand on
`twin.cell.base`."""

from twin.cell.docking import Cell, build_cell
from twin.cell.inspection import InspectionCell, build_inspection_cell

__all__ = ["Cell", "InspectionCell", "build_cell", "build_inspection_cell"]
