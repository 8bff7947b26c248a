"""The control loop: controllers, the stage machine, the episode, metrics of the recorded series."""
