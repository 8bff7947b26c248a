# The closed-loop grasp-hold-release episode (paper Fig. 4).
defaults:
  - schema
  - _self_
name: episode
