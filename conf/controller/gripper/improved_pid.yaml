# Positional PID with integral separation and derivative on measurement.
defaults:
  - schema
  - _self_
name: improved_pid
presets:  # sample_hz -> gains; kp 1/s, ki 1/s^2, kd dimensionless (position error in m -> velocity in m/s)
  "10": {kp: 7, ki: 10, kd: 0}
  "20": {kp: 14, ki: 40, kd: 0}
  "30": {kp: 21, ki: 90, kd: 0}
  "40": {kp: 28, ki: 160, kd: 0}
integral_separation: 20.0e-6  # m
