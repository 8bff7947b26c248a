# @package _global_
# One full default episode with every frame recorded: the report's time responses
# (Fig. 7, Fig. 13, the jaw gap) and its frame strip of the six stages.
#   mvsim -m experiment=showcase
defaults:
  - override /task: episode

record:
  images: all

hydra:
  sweeper:
    params:
      seed: 0
