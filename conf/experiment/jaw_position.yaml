# @package _global_
# Table 3: jaw position control at 10-40 Hz.
#   mvsim -m experiment=jaw_position
defaults:
  - override /task: episode

stop_after: jaw_position
record:
  images: none
vbfm:
  calibration: paper   # no force is measured before the stop

hydra:
  sweeper:
    params:
      sample_hz: 10,20,30,40
