# Positional PID on the tips-to-object error.
defaults:
  - schema
  - _self_
name: positional_pid
presets:  # sample_hz -> gains; kp 1/s, ki 1/s^2, kd dimensionless (position error in m -> velocity in m/s)
  "10": {kp: 10.0, ki: 2.0, kd: 0.0}
  "20": {kp: 10.0, ki: 2.0, kd: 0.0}
  "30": {kp: 10.0, ki: 2.0, kd: 0.0}
  "40": {kp: 10.0, ki: 2.0, kd: 0.0}
