"""The inspection AGV's controllers: driving to a station under tracker feedback
(`drive`) and the 3-axis gantry's moves (`gantry`). Like `twin.controllers.hexapod`, they move the
mechanism only through its actuators."""
