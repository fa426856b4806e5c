"""The docking's safety stops: a `StopRun` halts the motion (the legs hold where they are)
and ends the run with its reason; everything measured up to then stays in the report.

Two watches look at the lugs and their forks every 10 ms of every motion and settle:
- `ContactWatch` reads MuJoCo's contacts between each lug and its fork's ears and bottom: the
  truth. As the stop decision (`dock.watch = "contacts"`) it is an oracle; beside the real
  watch it records what really touched, and stops the run at a collision (deeper than
  `dock.collision_depth_um`) that the real watch let through;
- `clearance.ClearanceWatch`, the real cell's watch (`dock.watch = "estimate"`): the
  clearance on the design geometry at the pose the controller believes, with a latency.
"""

from __future__ import annotations

from twin.kernel.errors import TwinError


class StopRun(TwinError):
    """A safety stop: the motion is halted and the run ends with this reason."""


class ContactWatch:
    """Unplanned contacts between the part's lugs and the fixture's ears and fork bottoms."""

    def __init__(self, model, data, depth: float = 0.0):
        """Any contact is a fault when `depth` is 0 (the oracle); otherwise only one deeper
        than `depth` [m], and shallower touches are counted."""
        self.model, self.data, self.depth = model, data, depth
        self.deepest = 0.0  # the deepest true contact seen [m]
        self.first_touch: float | None = None  # when a lug first touched [s]
        lugs = [model.geom(f"part/lug{k}_collision").id for k in (1, 2, 3)]
        ears = [model.geom(f"fixture/fork{k}_{e}").id for k in (1, 2, 3) for e in ("ear_near", "ear_far", "bottom")]
        self._pairs = {(a, b) for a in lugs for b in ears} | {(b, a) for a in lugs for b in ears}

    def fault(self) -> str | None:
        d, m = self.data, self.model
        for i in range(d.ncon):
            c = d.contact[i]
            if (c.geom1, c.geom2) in self._pairs and c.dist < 0:
                if self.first_touch is None:
                    self.first_touch = float(d.time)
                self.deepest = max(self.deepest, -c.dist)
                if -c.dist > self.depth:
                    what = "unplanned contact" if not self.depth else "collision the watch let through"
                    return (f"{what} between {m.geom(c.geom1).name} and {m.geom(c.geom2).name} "
                            f"at t = {d.time:.3f} s ({-c.dist * 1e3:.4f} mm deep)")
        return None
