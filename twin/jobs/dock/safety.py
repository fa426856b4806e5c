"""The docking's safety stops: a `StopRun` halts the motion (the legs hold where they are)
and ends the run with its reason; everything measured up to then stays in the report.

The lug–ear contact watch reads MuJoCo's contacts between each lug and its fork's ears and
bottom, at any depth, every `MONITOR_EVERY` physics steps of every motion and settle.
"""

from __future__ import annotations

from twin.errors import TwinError


class StopRun(TwinError):
    """A safety stop: the motion is halted and the run ends with this reason."""


class ContactWatch:
    """Unplanned contacts between the part's lugs and the fixture's ears and fork bottoms."""

    def __init__(self, model, data):
        self.model, self.data = model, data
        lugs = [model.geom(f"part/lug{k}_collision").id for k in (1, 2, 3)]
        ears = [model.geom(f"fixture/fork{k}_{e}").id for k in (1, 2, 3) for e in ("ear_near", "ear_far", "bottom")]
        self._pairs = {(a, b) for a in lugs for b in ears} | {(b, a) for a in lugs for b in ears}

    def fault(self) -> str | None:
        d, m = self.data, self.model
        for i in range(d.ncon):
            c = d.contact[i]
            if (c.geom1, c.geom2) in self._pairs and c.dist < 0:
                return (f"unplanned contact between {m.geom(c.geom1).name} and {m.geom(c.geom2).name} "
                        f"at t = {d.time:.3f} s ({-c.dist * 1e6:.1f} µm deep)")
        return None
