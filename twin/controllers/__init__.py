"""The controllers: they move the mechanisms (the hexapod, the AGVs and the gantry) only
through their actuators (ARCHITECTURE.md)."""
