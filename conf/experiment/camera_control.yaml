# @package _global_
# Table 2: the paper's camera before and after camera control, and other zoom settings.
#   mvsim -m experiment=camera_control
defaults:
  - override /task: preview

hydra:
  sweeper:
    params:
      camera.zoom.focal_length: 0.02,0.025,0.03,0.035
