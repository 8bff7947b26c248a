# mvsim primary config: the paper's Fig. 19 default scenario, SI units.
defaults:
  - mvsim_schema
  - camera: ideal
  - gripper: default
  - actuator: ideal        # or piezo: realistic piezo stage and jaws (conf/actuator/piezo.yaml)
  - object: paper          # or hydrogel, cell: viscoelastic (conf/object/)
  - object/motion: static  # or drift, flow, brownian, oscillation: the medium moves it (conf/object/motion/)
  - medium: air            # or water (conf/medium/)
  - controller/gripper: incremental_pid
  - controller/jaw: p
  - controller/force: positional_pid
  - task: episode
  - _self_
  # experiment files (# @package _global_) override the values above
  - experiment: null
  # sweeps run in parallel worker processes (hydra-joblib-launcher), n_jobs = all cores
  - override hydra/launcher: joblib
  # the basic sweeper's grid (or a fraction of it: hydra.sweeper.fraction), its jobs checked by a covering subset
  - override hydra/sweeper: design
  - override hydra/job_logging: mvsim

sample_hz: 30            # Hz, control and camera sample frequency
seed: 0
reference_force: 65.0e-6 # N
stop_after: null         # null or a stage: gripper_position, camera_control, jaw_position, force_control, hold, release
overwrite: false         # a run directory that holds a run: replace it
resume: false            # ... or keep it if it finished with the same config, and rerun anything else

hydra:
  # Unique even for runs started in the same instant: microseconds and a random suffix.
  run:
    dir: outputs/${now:%Y-%m-%d}/${now:%H-%M-%S.%f}-${mvsim_uid:}
  sweep:
    dir: outputs/multirun/${now:%Y-%m-%d}/${now:%H-%M-%S.%f}-${mvsim_uid:}
    subdir: ${hydra.job.num}
  # Claims run directories and writes sweep manifests (mvsim/runner/sweep.py); the only callback allowed.
  callbacks:
    run_directories:
      _target_: mvsim.runner.sweep.RunDirectories
  job:
    chdir: false
