"""The plant: the gripper's actuators, the soft object and their contacts (pymunk), as plain scene geometry."""
