"""Cross-field checks of a docking scenario that no single key's range can express: the files
it names, the pin's fit against the modelled joint, the instruments' layout."""

from __future__ import annotations

from pathlib import Path

from twin.kernel.errors import ScenarioError
from twin.kernel.pointsio import read_named
from twin.scenario.dock import FIXTURE_POINTS, PART_POINTS, SHAPE_FORMATS, DockScenario


def _check_files(s: DockScenario) -> None:
    """The cell's data files are read now, so that a bad row is named before anything runs."""
    if s.part.points_file:
        read_named(s.part.points_file, PART_POINTS, "the part's points")
    if s.forks.receivers_file:
        read_named(s.forks.receivers_file, FIXTURE_POINTS, "the fixed side's receivers")
    if s.part.shape_file:
        shape = Path(s.part.shape_file)
        if shape.suffix.lower() not in SHAPE_FORMATS:
            raise ScenarioError(f"{s.path}: part.shape_file {shape.name!r} is not an STL or OBJ mesh")
        if not shape.is_file():
            raise ScenarioError(f"{s.path}: part.shape_file: no such file {shape}")
        if shape.suffix.lower() == ".stl" and _ascii_stl(shape):
            raise ScenarioError(f"{s.path}: part.shape_file {shape}: an ASCII STL; MuJoCo reads binary STL "
                                "(export it binary, or as OBJ)")


def _ascii_stl(path: Path) -> bool:
    """A binary STL is an 80-byte header, a face count and 50 bytes a face; anything else that
    starts with "solid" is the ASCII form."""
    with path.open("rb") as fh:
        head = fh.read(84)
    if len(head) < 84:
        return head.lstrip().startswith(b"solid")
    faces = int.from_bytes(head[80:84], "little")
    return head.lstrip().startswith(b"solid") and path.stat().st_size != 84 + 50 * faces


def _check_fit(s: DockScenario) -> None:
    """The pin's fit belongs to the modelled joint: the lug's bore is the modelled lug hole, the
    ears' bore the modelled ear hole or a bush inside it, and the pin enters both."""
    from twin.kernel import fits

    src, j = s.path, s.joints
    for key in ("pin", "lug_bore", "ear_bore"):
        fits.limits(getattr(j, key), f"{src}: joints.{key} = ")
    lug, ear = fits.nominal(j.lug_bore) * 1e3, fits.nominal(j.ear_bore) * 1e3
    if abs(lug - s.part.hole_diameter_mm) > 1e-9:
        raise ScenarioError(f"{src}: joints.lug_bore ({j.lug_bore!r}) is not the modelled lug hole "
                            f"(part.hole_diameter_mm = {s.part.hole_diameter_mm:g})")
    if ear > s.forks.hole_diameter_mm + 1e-9:
        raise ScenarioError(f"{src}: joints.ear_bore ({j.ear_bore!r}) is larger than the modelled ear hole "
                            f"(forks.hole_diameter_mm = {s.forks.hole_diameter_mm:g}); a bush's bore lies inside it")
    try:
        j.pin_fit()
    except ScenarioError as exc:
        raise ScenarioError(f"{src}: {exc}") from None


def check(s: DockScenario) -> None:
    """Cross-field checks that no single key's range can express."""
    src = s.path
    _check_files(s)
    if len(s.igps.transmitters) < 2:
        raise ScenarioError(f"{src}: igps.transmitters needs at least 2 entries, got "
                            f"{len(s.igps.transmitters)}")
    for i, p in enumerate(s.forks.receivers_m):
        if len(p) != 3:
            raise ScenarioError(f"{src}: forks.receivers_m[{i}] must be [x, y, z], got {list(p)}")
    for i, yz in enumerate(s.part.lug_yz_m):
        if len(yz) != 2:
            raise ScenarioError(f"{src}: part.lug_yz_m[{i}] must be [y, z], got {list(yz)}")
    if s.forks.hole_diameter_mm < s.part.hole_diameter_mm:
        raise ScenarioError(f"{src}: forks.hole_diameter_mm ({s.forks.hole_diameter_mm}) is smaller "
                            f"than part.hole_diameter_mm ({s.part.hole_diameter_mm}); the camera "
                            "must see the lug hole through the ear hole")
    _check_fit(s)
    if s.part.hole_diameter_mm >= s.part.lug_width_mm:
        raise ScenarioError(f"{src}: part.hole_diameter_mm must be smaller than part.lug_width_mm")
    if s.forks.plunger_radius_mm * 2 <= s.forks.hole_diameter_mm:
        raise ScenarioError(f"{src}: forks.plunger_radius_mm must put the tips outside the ear hole "
                            f"(> {s.forks.hole_diameter_mm / 2} mm)")
    if s.dock.variance_components and s.dock.estimator != "joint":
        raise ScenarioError(f"{src}: dock.variance_components needs dock.estimator = \"joint\"")
    if (s.dock.estimator == "joint" or s.dock.compare_estimators) and s.dock.fixture_reference != "measured":
        raise ScenarioError(f"{src}: the joint estimator (dock.estimator, dock.compare_estimators) needs "
                            "dock.fixture_reference = \"measured\": "
                            "it adjusts the part against the fixture's own receivers")
    if s.hexapod.platform_radius_m >= s.hexapod.base_radius_m * 1.5:
        raise ScenarioError(f"{src}: hexapod.platform_radius_m must be < 1.5 × base_radius_m")
