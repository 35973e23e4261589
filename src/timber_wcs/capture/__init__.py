"""Everything that talks to devices: cameras, robots, the robot controller."""
