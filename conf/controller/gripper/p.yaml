# Proportional gripper position control (the original generation's choice).
defaults:
  - schema
  - _self_
name: p
presets:  # sample_hz -> gains; kp 1/s, ki 1/s^2, kd dimensionless (position error in m -> velocity in m/s)
  "10": {kp: 5, ki: 0, kd: 0}
  "20": {kp: 10, ki: 0, kd: 0}
  "30": {kp: 15, ki: 0, kd: 0}
  "40": {kp: 20, ki: 0, kd: 0}
