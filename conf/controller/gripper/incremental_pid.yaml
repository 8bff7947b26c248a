# Incremental (velocity-form) PID, the paper's choice for gripper position control.
defaults:
  - schema
  - _self_
name: incremental_pid
presets:  # sample_hz -> gains; per sample, dimensionless (position increment per period; see mvsim/control/controllers.py)
  "10": {kp: 0.05, ki: 0.95, kd: 0}
  "20": {kp: 0.08, ki: 0.9, kd: 0}
  "30": {kp: 0.1, ki: 0.8, kd: 0}
  "40": {kp: 0.1, ki: 0.8, kd: 0}
