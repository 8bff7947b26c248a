# Incremental (velocity-form) PID force control.
defaults:
  - schema
  - _self_
name: incremental_pid
presets:  # sample_hz -> gains; per sample, m/N (jaw position increment per period; see mvsim/control/controllers.py)
  "10": {kp: 0.009, ki: 0.108, kd: 0}
  "20": {kp: 0.009, ki: 0.108, kd: 0}
  "30": {kp: 0.009, ki: 0.108, kd: 0}
  "40": {kp: 0.009, ki: 0.108, kd: 0}
