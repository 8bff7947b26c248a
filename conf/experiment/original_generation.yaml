# @package _global_
# The paper's original generation, approximated: P control of the gripper and of the force
# at 10 Hz with the find-peaks gap method. (Its two-state jaw closing and 1.8 mm field of
# view are not modelled: the jaw stage is the new single-state one.)
#   mvsim -m experiment=original_generation
defaults:
  - override /task: episode
  - override /controller/gripper: p
  - override /controller/force: p

stop_after: hold
hold:
  duration: 0.5
record:
  images: none
vision:
  gap_method: find_peaks

hydra:
  sweeper:
    params:
      sample_hz: 10
