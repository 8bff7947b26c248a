# @package _global_
# Table 2's original generation, approximated: one fixed camera without camera control whose
# view is the original 1.8 x 1.8 mm motion range (f = 24.9 mm at Zc = 44.83 mm); the gripper
# starts nearer the object so that its tips are in that smaller view.
#   mvsim -m experiment=camera_original
defaults:
  - override /task: preview

camera:
  focal_length: 0.0249
  zoom:
    focal_length: 0.0249
    distance: 0.04483
gripper:
  position: [1.0e-3, 0.0, 5.0e-3]

hydra:
  sweeper:
    params:
      seed: 0
