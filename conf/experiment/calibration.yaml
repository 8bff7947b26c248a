# @package _global_
# Fig. 10 and the claim that neither jaw velocity nor camera changes the calibration line.
#   mvsim -m experiment=calibration
defaults:
  - override /task: calibration

record:
  images: none

hydra:
  sweeper:
    params:
      calibration.jaw_velocity: 10e-6,20e-6,40e-6
      camera.zoom.focal_length: 0.03,0.035
