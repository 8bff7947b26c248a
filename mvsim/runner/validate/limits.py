"""The bounds of single keys and of a run's work (SI units; grey levels 0-255; px for image sizes)."""

from __future__ import annotations

# Share of the lumped object's linear range a reference squeeze may use; the
# rest is margin for the force overshoot of the closed loop.
LINEAR_MARGIN = 0.8

# -- limits of single keys --------------------------------------------------------------------
MIN_SAMPLE_HZ, MAX_SAMPLE_HZ = 1.0, 1000.0  # Hz
MIN_PHYSICS_STEP, MAX_PHYSICS_STEP = 1e-6, 1.0  # s
MAX_DURATION = 600.0  # s, any one timeout, duration or settle time
MIN_VELOCITY, MAX_VELOCITY = 1e-7, 1.0  # m/s: 0.1 um/s crosses a 500 um object in 80 min
MAX_ANGULAR_VELOCITY = 100.0  # rad/s
MAX_TIME_CONSTANT = 10.0  # s, actuator lag
# Piezo axes (mvsim.sim.actuators): discretised exactly, so no bound ties them to the physics step.
MAX_PIEZO_GAIN = 10.0  # m of displacement per m of drive
MAX_NATURAL_FREQUENCY = 1e5  # Hz
MAX_DAMPING_RATIO = 10.0
MAX_HYSTERESIS_RATE = 1e9  # 1/m, Bouc-Wen beta and |gamma|: a loop saturating within 1 nm of drive
MAX_CREEP_FACTOR = 0.1  # per creep element
MAX_CREEP_ELEMENTS = 8
MAX_CREEP_TIME = 1e4  # s
MIN_SIZE, MAX_SIZE = 1e-7, 0.1  # m, any part, gap or stroke
MAX_POSITION = 1.0  # m, |coordinate| of the camera, gripper and object
MIN_FOCAL_LENGTH, MAX_FOCAL_LENGTH = 1e-4, 1.0  # m
MIN_PIXEL_SIZE, MAX_PIXEL_SIZE = 1e-8, 1e-3  # m
MIN_IMAGE_SIDE = 16  # px
MAX_PIXELS = 16e6  # px per frame (w * h): 16 MB per mono8 frame, 64 MB for its float canvas
MAX_NOISE_STD = 255.0  # grey levels
MAX_BLUR_SIGMA = 50.0  # px; the blur kernel spans 8 sigma
SENSOR_MODELS = ("ideal", "photon")
AUTOFOCUS_METHODS = ("none", "sweep", "hill_climb")  # mvsim.control.autofocus.SEARCHES and none
AUTOFOCUS_MEASURES = ("laplacian", "tenengrad")  # mvsim.vision.focus.MEASURES
MAX_FOCUS_OFFSET = 5e-3  # m: a focus search over more than the working distance's tenth is not a focus search
MAX_AUTOFOCUS_FRAMES = 1000
MAX_TURN = 0.5  # rad: place.angle and its turn from gripper.angle (the axis fit reads angles within +-pi/2; jaws near the image's v axis are no bars)
RELEASE_METHODS = ("plunger", "vibration")  # mvsim.control.release.Release
MAX_VIBRATION_AMPLITUDE = 20e-6  # m: a piezo-driven tip's vibration is microns; more is a stroke, not a vibration
MAX_VIBRATION_FREQUENCY = 1e6  # Hz: beyond, the tip is no longer a rigid body
MOTION_MODELS = ("static", "drift", "flow", "oscillation")  # mvsim.sim.medium.Medium.velocity
MAX_MEDIUM_VELOCITY = 0.01  # m/s: 10 mm/s crosses the zoomed view in a tenth of a second
MIN_VISCOSITY, MAX_VISCOSITY = 1e-6, 10.0  # Pa s: below any gas, above glycerol (1.4)
MIN_TEMPERATURE, MAX_TEMPERATURE = 200.0, 400.0  # K
MAX_FULL_WELL = 1e7  # e-
MAX_READ_NOISE = 1e4  # e-
MAX_SENSOR_GAIN = 1e3  # linear, 60 dB
MAX_EXPOSURE = 100.0  # of the full well at grey 255 (above 1 saturates)
MIN_F_NUMBER, MAX_F_NUMBER = 0.5, 64.0
MAX_LATENCY = 100  # periods
MAX_LABEL = 80  # characters
MAX_DROP_RATE = 0.9  # a loop that sees one frame in ten still sees some
MAX_SHIFT_PX = 1000.0
MAX_FILTER_SIZE = 31  # px, median filter aperture
MAX_DECIMATION = 16
MAX_CONTACT_CLEARANCE_PX = 5.0  # px of background left between a jaw face and the object
MAX_AXIS_FRAMES = 1000  # frames of a camera the gripper axis is fitted on before it is held
MAX_OUTLINE_VERTICES = 16384
MAX_STIFFNESS = 1e4  # N/m
MIN_DENSITY, MAX_DENSITY = 1.0, 3e4  # kg/m^3: a foam to the densest metals
MAX_FORCE = 1.0  # N (reference force, substrate friction)
MAX_WORK_OF_ADHESION = 10.0  # J/m^2, far above any surface's (~0.1)
ADHESION_MODELS = ("jkr", "dmt")
MIN_ADHESION_RANGE = 0.3e-9  # m: no cohesive zone is shorter than the van der Waals cutoff, ~0.2-0.4 nm
MAX_ADHESION_RANGE = 1e-3  # m
MAX_FRICTION = 10.0  # Coulomb coefficient
MAX_RELAXATION_TIME = 1.0  # s, Kelvin-Voigt retardation
MAX_STRESS_RELAXATION_TIME = 1e4  # s, a Maxwell arm's
# The object is massless (quasi-static): its inertial time must be this far below every time the run
# resolves, or the inertia the model drops would show.
MAX_INERTIAL_SHARE = 0.1
MAX_STRAIN = 0.1  # squeeze / diameter up to which the linear (paper Eq. 6) object is taken to hold
MAX_GAIN = 1e6  # any controller gain
MAX_SETTLE_BAND_PX = 100.0  # px
MAX_LENGTH_MEASUREMENTS = 1000
MAX_REPEATS = 10_000  # stability.repeats
MAX_SEED = 2**63 - 1
MAX_SWEEP_JOBS = 10**7  # max_jobs: a multirun's jobs are composed one by one before the first runs
# -- limits of a run's work, from its longest possible stages ------------------------------------
MAX_PERIODS = 2e5  # control periods: each renders, measures and keeps a state record in memory
MAX_PHYSICS_STEPS = 5e7  # physics steps, ~25 us each in contact here: ~20 min
MAX_RENDERED_PIXELS = 5e10  # pixels rendered over the run (with noise ~20 ms per Mpx here: ~17 min)


def linear_squeeze_range(obj) -> float:
    """Largest squeeze, m, for which the object's linear law (paper Eq. 6) is taken to hold: MAX_STRAIN of D."""
    return MAX_STRAIN * obj.diameter


# -- single keys ------------------------------------------------------------------------------
