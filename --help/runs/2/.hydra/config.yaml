camera:
  focal_length: 0.01
  pixel_size: 1.0e-06
  resolution:
  - 1000
  - 1000
  principal_point: null
  position:
  - 0.005
  - -0.0002
  - 0.05
  noise_std: 0.0
  blur_sigma: 0.0
  zoom:
    focal_length: 0.035
    distance: 0.03923
    focus_distance: null
  sensor:
    model: ideal
    full_well: 10500.0
    read_noise: 2.4
    bit_depth: 12
    gain: 1.0
    exposure: 1.0
  optics:
    f_number: null
    focus_distance: null
    wavelength: 5.5e-07
  illumination:
    vignetting: 0.0
    gradient: 0.0
gripper:
  position:
  - 0.0
  - 0.0006
  - 0.005
  angle: 0.0
  jaw_gap: 0.0005
  plunger_position: 0.0
  reach: 0.004
  jaw_width: 4.0e-05
  tip_length: 0.0002
  jaw_length: 0.0038
  thickness: 0.00034
  plunger_width: 0.0002
  plunger_length: 0.003
  plunger_setback: 0.0006
  plunger_stroke: 0.0012
  max_jaw_gap: 0.0006
  friction: 0.3
  stage:
    max_velocity: 0.005
    time_constant: 0.005
    model: ideal
    piezo:
      stroke: 0.002
      gain: 1.0
      natural_frequency: 150.0
      damping_ratio: 0.05
      hysteresis:
        alpha: 0.0
        beta: 600.0
        gamma: 600.0
      creep:
        factor: 0.0
        time_constants:
        - 0.1
        - 1.0
        - 10.0
        - 100.0
  rotation:
    max_velocity: 0.5
    time_constant: 0.005
    model: ideal
    piezo:
      stroke: 0.0004
      gain: 1.0
      natural_frequency: 800.0
      damping_ratio: 0.1
      hysteresis:
        alpha: 0.4
        beta: 2250.0
        gamma: 2250.0
      creep:
        factor: 0.015
        time_constants:
        - 0.1
        - 1.0
        - 10.0
        - 100.0
  jaws:
    max_velocity: 0.0015
    time_constant: 0.002
    model: ideal
    piezo:
      stroke: 0.0004
      gain: 1.0
      natural_frequency: 800.0
      damping_ratio: 0.1
      hysteresis:
        alpha: 0.4
        beta: 2250.0
        gamma: 2250.0
      creep:
        factor: 0.015
        time_constants:
        - 0.1
        - 1.0
        - 10.0
        - 100.0
  plunger:
    max_velocity: 0.002
    time_constant: 0.002
    model: ideal
    piezo:
      stroke: 0.0004
      gain: 1.0
      natural_frequency: 800.0
      damping_ratio: 0.1
      hysteresis:
        alpha: 0.4
        beta: 2250.0
        gamma: 2250.0
      creep:
        factor: 0.015
        time_constants:
        - 0.1
        - 1.0
        - 10.0
        - 100.0
object:
  diameter: 0.0005
  stiffness: 2.7778
  position:
  - 0.0052
  - -0.0002
  - 0.005
  density: 1000.0
  relaxation_time: 0.0005
  viscoelastic:
    stiffness: 0.0
    relaxation_time: 0.0
  substrate_friction: 2.0e-06
  adhesion:
    model: jkr
    work: 0.02
    tip_radius: null
    edge_radius: 1.0e-06
    range: 1.0e-07
    variation: 0.1
controller:
  gripper:
    name: incremental_pid
    presets:
      '10':
        kp: 0.05
        ki: 0.95
        kd: 0.0
      '20':
        kp: 0.08
        ki: 0.9
        kd: 0.0
      '30':
        kp: 0.1
        ki: 0.8
        kd: 0.0
      '40':
        kp: 0.1
        ki: 0.8
        kd: 0.0
    gains:
      kp: null
      ki: null
      kd: null
    output_limit: null
    integral_separation: null
  jaw:
    name: p
    presets:
      '10':
        kp: 6.0
        ki: 0.0
        kd: 0.0
      '20':
        kp: 12.0
        ki: 0.0
        kd: 0.0
      '30':
        kp: 18.0
        ki: 0.0
        kd: 0.0
      '40':
        kp: 24.0
        ki: 0.0
        kd: 0.0
    gains:
      kp: null
      ki: null
      kd: null
    output_limit: null
    integral_separation: null
  force:
    name: positional_pid
    presets:
      '10':
        kp: 1.08
        ki: 0.054
        kd: 0.0036
      '20':
        kp: 2.16
        ki: 0.216
        kd: 0.0036
      '30':
        kp: 3.24
        ki: 0.486
        kd: 0.0036
      '40':
        kp: 4.32
        ki: 0.864
        kd: 0.0036
    gains:
      kp: null
      ki: null
      kd: null
    output_limit: null
    integral_separation: null
task:
  name: episode
scene:
  background: 220
  object: 160
  gripper: 20
  plunger: 90
  outline_vertices: 1440
vision:
  gap_method: center_point
  jaw_core_threshold: 55
  jaw_threshold: 120
  plunger_threshold: 125
  object_threshold: 190
  filter_size: 3
  decimation: 4
  contact_clearance_px: 0.25
vbfm:
  calibration: paper
gripper_position:
  settle_band_px: 0.5
  settle_time: 0.2
  clearance: 5.0e-05
  timeout: 5.0
camera_control:
  duration: 0.2
jaw_position:
  target_gap: 0.0
  end_gap: 2.0e-07
  timeout: 3.0
  mode: single
  length_measurements: 1
  fast_velocity: 0.0005
  slow_gap: 6.0e-05
  slow_velocity: 6.0e-05
force_control:
  band: 0.02
  settle_time: 0.5
  timeout: 5.0
hold:
  duration: 2.0
  regulate: true
release:
  opening: 0.00012
  jaw_velocity: 0.0002
  push_beyond: 0.0001
  plunger_velocity: 0.001
  timeout: 5.0
calibration:
  jaw_velocity: 2.0e-05
  approach_gap: 5.0e-06
  squeeze: 0.8
stability:
  repeats: 40
  noise_std: 2.0
record:
  images: none
physics:
  max_step: 0.005
faults:
  latency: 0
  drop_rate: 0.0
  exposure:
    start: null
    duration: 0.0
    factor: 1.0
  stuck:
    start: null
    duration: 0.0
  shift:
    start: null
    duration: 0.0
    offset:
    - 0.0
    - 0.0
sample_hz: 30.0
seed: 0
label: ''
reference_force: 8.0e-05
stop_after: force_control
overwrite: true
resume: false
max_jobs: 5000
