"""One module per physical component: each exposes the force/torque it produces from the motion
of its ports (compiled with numba, inlined into the drive-train kernel in model/drivetrain.py)."""
