"""The frames every node, file and tool names: the tracker's own and the robot base frame R1."""

TRACKER_FRAME = "laser_tracker"
"""The tracker's own frame, in which it reports points."""
BASE_FRAME = "scara_base"
"""The robot base frame R1 of the paper: origin O1 on axis 1, z along axis 1, x along x1' at q1 = 0."""
