# Incremental (velocity-form) PID force control.
defaults:
  - schema
  - _self_
name: incremental_pid
presets:  # sample_hz -> gains; kp m/(N s), ki m/(N s^2), kd m/N (force error in N -> jaw velocity in m/s)
  "10": {kp: 1.0, ki: 3.0, kd: 0.01}
  "20": {kp: 1.0, ki: 3.0, kd: 0.01}
  "30": {kp: 1.0, ki: 3.0, kd: 0.01}
  "40": {kp: 1.0, ki: 3.0, kd: 0.01}
