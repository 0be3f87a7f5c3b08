"""Runtime perception while the robot works: M1 masks and tracker, M2 pose, vacancy, UpdateState."""
