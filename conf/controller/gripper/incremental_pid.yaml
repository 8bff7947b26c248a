# Incremental (velocity-form) PID, the paper's choice for gripper position control.
defaults:
  - schema
  - _self_
name: incremental_pid
presets:  # sample_hz -> gains; kp 1/s, ki 1/s^2, kd dimensionless (position error in m -> velocity in m/s)
  "10": {kp: 12.0, ki: 5.0, kd: 0.0}
  "20": {kp: 12.0, ki: 5.0, kd: 0.0}
  "30": {kp: 12.0, ki: 5.0, kd: 0.0}
  "40": {kp: 12.0, ki: 5.0, kd: 0.0}
