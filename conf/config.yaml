# mvsim primary config: the paper's Fig. 19 default scenario, SI units.
defaults:
  - mvsim_schema
  - camera: paper
  - gripper: default
  - object: soft_ball
  - controller/gripper: incremental_pid
  - controller/jaw: p
  - controller/force: positional_pid
  - task: episode
  - _self_
  # experiment files (# @package _global_) override the values above
  - experiment: null
  # sweeps run in parallel worker processes (hydra-joblib-launcher), n_jobs = all cores
  - override hydra/launcher: joblib

sample_hz: 30            # Hz, control and camera sample frequency
seed: 0
reference_force: 65.0e-6 # N
stop_after: null         # null or a stage: gripper_position, camera_control, jaw_position, force_control, hold, release

hydra:
  run:
    dir: outputs/${now:%Y-%m-%d}/${now:%H-%M-%S}
  sweep:
    dir: outputs/multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
