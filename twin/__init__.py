"""twin: a physics-simulated digital twin of measurement-assisted assembly of large parts."""

__version__ = "0.1.0"
