"""Virtual instruments: they read the simulated world the way real ones read the shop floor.

Every instrument returns `Reading`s — time, instrument, target, measured value, true value,
validity and fault — with noise drawn from its own seeded stream (`twin.kernel.seeding`), range and
line-of-sight limits checked against the MuJoCo geometry, and faults carried in the
reading rather than hidden in a number. Estimation code gets `Reading.measured` and the
instruments' *calibrated* poses; `Reading.true` and the true poses are for reports only.

- `igps`: transmitters measuring azimuth/elevation of receivers (SPEC §3)
- `tracker`: laser tracker range/azimuth/elevation of an SMR
- `plungers`: the physical spring plungers of the forks
- `cameras`: off-screen rendered measurement and monitoring cameras
- `encoders`: hexapod leg and gantry axis encoders
"""

from twin.instruments.reading import Reading, ReadingLog

__all__ = ["Reading", "ReadingLog"]
