# @package _global_
# Fig. 9: 40 repeated length measurements of one noisy scene.
#   mvsim -m experiment=stability
defaults:
  - override /task: stability

hydra:
  sweeper:
    params:
      seed: 0
