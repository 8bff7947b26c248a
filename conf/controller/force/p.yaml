# Proportional force control.
defaults:
  - schema
  - _self_
name: p
presets:  # sample_hz -> gains; kp m/(N s), ki m/(N s^2), kd m/N (force error in N -> jaw velocity in m/s)
  "10": {kp: 1.0, ki: 0.0, kd: 0.0}
  "20": {kp: 1.0, ki: 0.0, kd: 0.0}
  "30": {kp: 1.0, ki: 0.0, kd: 0.0}
  "40": {kp: 1.0, ki: 0.0, kd: 0.0}
