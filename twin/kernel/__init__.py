"""The kernel: what every layer may use and that uses nothing of twin's: errors, poses and
units, seeding, meshes, the papers' figures, the time law, the iGPS field's form, signals, the
output directory, the command line's values, ISO 286 fits, the hexapod's kinematics, point files
and synthetic images (ARCHITECTURE.md)."""
