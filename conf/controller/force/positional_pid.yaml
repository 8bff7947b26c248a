# Positional PID force control, the paper's choice.
defaults:
  - schema
  - _self_
name: positional_pid
presets:  # sample_hz -> gains; kp m/(N s), ki m/(N s^2), kd m/N (force error in N -> jaw closing velocity in m/s)
  "10": {kp: 1.08, ki: 0.054, kd: 0.0036}
  "20": {kp: 2.16, ki: 0.216, kd: 0.0036}
  "30": {kp: 3.24, ki: 0.486, kd: 0.0036}
  "40": {kp: 4.32, ki: 0.864, kd: 0.0036}
