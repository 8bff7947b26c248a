"""The camera: projection, rendering of the scene, the sensor's exposure and noise."""
