# Proportional force control.
defaults:
  - schema
  - _self_
name: p
presets:  # sample_hz -> gains; kp m/(N s), ki m/(N s^2), kd m/N (force error in N -> jaw closing velocity in m/s)
  "10": {kp: 1.08, ki: 0, kd: 0}
  "20": {kp: 2.16, ki: 0, kd: 0}
  "30": {kp: 3.24, ki: 0, kd: 0}
  "40": {kp: 4.32, ki: 0, kd: 0}
