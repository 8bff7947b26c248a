# PI force control.
defaults:
  - schema
  - _self_
name: pi
presets:  # sample_hz -> gains; kp m/(N s), ki m/(N s^2), kd m/N (force error in N -> jaw closing velocity in m/s)
  "10": {kp: 0.9, ki: 0.09, kd: 0}
  "20": {kp: 1.8, ki: 0.36, kd: 0}
  "30": {kp: 2.7, ki: 0.81, kd: 0}
  "40": {kp: 3.6, ki: 1.44, kd: 0}
