# Proportional jaw position control on G1 = (G2 - Lo) / 2 (paper Eq. 5).
defaults:
  - schema
  - _self_
name: p
presets:  # sample_hz -> gains; kp 1/s (gap in m -> jaw velocity in m/s)
  "10": {kp: 8.0, ki: 0.0, kd: 0.0}
  "20": {kp: 8.0, ki: 0.0, kd: 0.0}
  "30": {kp: 8.0, ki: 0.0, kd: 0.0}
  "40": {kp: 8.0, ki: 0.0, kd: 0.0}
