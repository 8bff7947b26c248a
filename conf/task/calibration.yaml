# Squeeze at a constant jaw velocity and fit F = k L + b (paper Eq. 6, Fig. 10).
defaults:
  - schema
  - _self_
name: calibration
