# Proportional jaw position control on G1 = (G2 - Lo) / 2 (paper Eq. 5).
defaults:
  - schema
  - _self_
name: p
presets:  # sample_hz -> gains; kp 1/s (gap in m -> jaw velocity in m/s)
  "10": {kp: 6, ki: 0, kd: 0}
  "20": {kp: 12, ki: 0, kd: 0}
  "30": {kp: 18, ki: 0, kd: 0}
  "40": {kp: 24, ki: 0, kd: 0}
