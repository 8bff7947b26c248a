# @package _global_
# Image Generation Simulator over several zoom focal lengths:
#   mvsim -m experiment=zoom_sweep
defaults:
  - override /task: preview

hydra:
  sweeper:
    params:
      camera.zoom.focal_length: 0.02,0.025,0.03,0.035
