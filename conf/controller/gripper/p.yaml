# Proportional gripper position control (the original generation's choice).
defaults:
  - schema
  - _self_
name: p
presets:  # sample_hz -> gains; kp 1/s, ki 1/s^2, kd dimensionless (position error in m -> velocity in m/s)
  "10": {kp: 6.0, ki: 0.0, kd: 0.0}
  "20": {kp: 6.0, ki: 0.0, kd: 0.0}
  "30": {kp: 6.0, ki: 0.0, kd: 0.0}
  "40": {kp: 6.0, ki: 0.0, kd: 0.0}
