"""mvsim: vision-based micromanipulation simulator (Yu and Hao, Actuators 2023, 12(2), 78)."""

__version__ = "0.1.0"
