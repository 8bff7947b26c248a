"""Typed configuration schemas, registered in Hydra's ConfigStore.

Every quantity is in SI units (m, N, s, Hz, rad); grey levels are 0-255.
The defaults are the paper's Fig. 19 scenario and its Table 2 cameras.
The schema checks types; :mod:`mvsim.validate` checks every key's range,
the rules between keys and the work a run asks for.
"""

from __future__ import annotations

import enum
import secrets
from dataclasses import dataclass, field
from typing import Dict, List, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import OmegaConf


class Stage(enum.Enum):
    """The six stages of the grasp-hold-release episode (paper Fig. 4)."""

    gripper_position = 1
    camera_control = 2
    jaw_position = 3
    force_control = 4
    hold = 5
    release = 6


class GapMethod(enum.Enum):
    """How the gap between the jaws is measured in the images (paper Sec. 3.5)."""

    center_point = 1
    find_peaks = 2


class ConfigError(ValueError):
    """A configuration value breaks a rule; the message names the full key."""

    def __init__(self, key: str, rule: str):
        super().__init__(f"{key}: {rule}")
        self.key = key
        self.rule = rule

    def __reduce__(self):
        # Rebuilt from key and rule when it crosses a process boundary (joblib workers).
        return (ConfigError, (self.key, self.rule))


@dataclass
class ZoomConfig:
    """Camera-control target (paper Table 2, right column)."""

    focal_length: float = 0.035  # m
    distance: float = 0.03923  # m, Zc after camera control
    # m from the optical centre to the plane in focus after camera control; None = refocus on the
    # same world height as before (an autofocus zoom). Only with optics.f_number set.
    focus_distance: Optional[float] = None


@dataclass
class SensorConfig:
    """How light becomes grey levels.

    ``ideal``: the scene's grey levels plus Gaussian ``camera.noise_std``.
    ``photon``: grey level g is a radiance giving g / 255 x ``exposure`` x
    ``full_well`` electrons; shot noise (variance = electrons), read noise,
    analog ``gain``, a ``bit_depth`` ADC whose top 8 bits form the mono8
    frame (EMVA 1288's linear camera model).
    """

    model: str = "ideal"  # "ideal" or "photon"
    full_well: float = 10500.0  # e-, saturation capacity
    read_noise: float = 2.4  # e-, temporal dark noise
    bit_depth: int = 12  # ADC bits
    gain: float = 1.0  # analog gain, linear (6 dB = 2)
    exposure: float = 1.0  # electrons at grey 255 as a share of the full well (the gain then scales them to DN)


@dataclass
class OpticsConfig:
    """Lens blur: diffraction and defocus through the depth of field (thin lens).

    A point at distance Z from the optical centre, with the lens focused at
    Z_f, blurs to a disc of diameter c = (f^2 / N) |1/Z_f - 1/Z| on the
    sensor (geometric optics, with f the pinhole model's principal distance,
    lens to sensor, and N the image-side working f-number); its Gaussian
    equivalent has sigma = c / 4. Diffraction adds sigma = 0.42 lambda N (the
    Airy disc's Gaussian fit). A part blurs by its outline's height nearest
    focus: a prism through the focal plane is drawn sharp, which is optimistic
    (its walls' out-of-focus parts would widen a backlit edge by about
    height x NA, several px after the zoom).
    """

    f_number: Optional[float] = None  # working f-number N; None = pinhole, everything sharp
    focus_distance: Optional[float] = None  # m, optical centre to the plane in focus; None = the imaged plane
    wavelength: float = 550e-9  # m, illumination (diffraction)


@dataclass
class IlluminationConfig:
    """Non-uniform backlight: relative irradiance 1 - vignetting (r / r_corner)^2 + gradient x (u / w - 0.5)."""

    vignetting: float = 0.0  # relative fall-off at the image corners
    gradient: float = 0.0  # relative change across the image width, left to right


@dataclass
class CameraConfig:
    """Virtual top-view pinhole camera (paper Eq. 1, Table 2)."""

    focal_length: float = 0.01  # m
    pixel_size: float = 1e-6  # m, square pixels
    resolution: List[int] = field(default_factory=lambda: [1000, 1000])  # [w, h] px
    principal_point: Optional[List[float]] = None  # [u0, v0] px; None = image centre
    position: List[float] = field(default_factory=lambda: [5e-3, -0.2e-3, 50e-3])  # m
    noise_std: float = 0.0  # grey levels, Gaussian noise (with sensor.model = photon: on top of shot and read noise)
    blur_sigma: float = 0.0  # px, Gaussian optical blur, on top of the lens' own
    zoom: ZoomConfig = field(default_factory=ZoomConfig)
    sensor: SensorConfig = field(default_factory=SensorConfig)
    optics: OpticsConfig = field(default_factory=OpticsConfig)
    illumination: IlluminationConfig = field(default_factory=IlluminationConfig)


@dataclass
class ActuatorConfig:
    """A velocity-commanded axis, as ``model`` (:mod:`mvsim.actuators`) has it move.

    ``ideal``: saturation at ``max_velocity``, then a first-order lag of
    ``time_constant``. ``piezo``: the command, saturated at ``max_velocity``,
    is integrated into a piezo's drive, which moves the axis through the
    hysteresis, creep and dynamics of ``piezo`` (``time_constant`` unused).
    """

    max_velocity: float = 2e-3  # m/s (rad/s for a rotary axis)
    time_constant: float = 2e-3  # s; 0 = the velocity follows the command at once
    model: str = "ideal"  # "ideal" or "piezo"
    piezo: PiezoConfig = field(default_factory=lambda: PiezoConfig())


# Piezo axes (issue 10). The model's structure, hysteresis and creep in series with the
# dynamics, is Rakotondrabe, Clevy & Lutz's ("Complete open loop control of hysteretic, creeped,
# and oscillating piezoelectric cantilevers", IEEE T-ASE 7(3), 2010); the Bouc-Wen form is
# Rakotondrabe's ("Bouc-Wen modeling and inverse multiplicative structure to compensate
# hysteresis nonlinearity in piezoelectric actuators", IEEE T-ASE 8(2), 2011). The values are
# representative of the ranges below, not identified on a device:
# - hysteresis: open-loop PZT "begins around 2 % (small-signal) and widens to a maximum of
#   10 % to 15 % under large-signal conditions" (PI, piezo tutorial); 23 % on Rakotondrabe's
#   piezocantilever (ACC 2012, Prandtl-Ishlinskii paper);
# - creep: dL(t) = dL(0.1 s) (1 + g log10(t / 0.1 s)), g = 0.01 to 0.02 per time decade (PI,
#   piezo tutorial), here a first-order element per decade;
# - resonance: piezoceramics offer "more than 1 kHz" of bandwidth (Rakotondrabe, ACC 2012), a
#   bender with its tip a few hundred Hz to ~1 kHz; a long-travel XY flexure stage carrying a
#   gripper ~100-200 Hz (no datasheet value checked); light damping.
# The strokes are what this scenario's travel needs. The microgripper's jaws run open loop (it
# has no position sensor); the stage is taken as run in closed loop on its own sensors, which
# "virtually eliminates" hysteresis and creep (PI tutorial), so that only its resonance is left:
# an open-loop stage (hysteresis.alpha 0.35, creep.factor 0.015) creeps ~20 um per time decade
# after the alignment, which no loop of the episode corrects.
@dataclass
class HysteresisConfig:
    """Bouc-Wen hysteresis on the drive u (m): x_h = d u - h, dh/dt = alpha d du/dt - beta |du/dt| h - gamma du/dt |h|.

    Rate-independent. The loop is bounded and the output follows the
    drive's direction for alpha >= 0, beta > 0, |gamma| <= beta and
    2 alpha beta < beta + gamma (Ismail, Ikhouane & Rodellar, "The
    hysteresis Bouc-Wen model, a survey", Arch. Comput. Methods Eng. 16,
    2009); h saturates at alpha d / (beta + gamma). The loop's width scales
    with beta times the drive's amplitude: with these values a loop over the
    whole jaw stroke is 16 % of its output wide, one over a tenth of it 3 %.
    """

    alpha: float = 0.4  # dimensionless; 0 = no hysteresis
    beta: float = 2250.0  # 1/m (1/rad for a rotary axis)
    gamma: float = 2250.0  # 1/m (1/rad for a rotary axis)


@dataclass
class CreepConfig:
    """Creep: first-order elements, each adding ``factor`` of a drive change (times d) over its time constant.

    One element per time decade approximates the logarithmic law's
    ``factor`` per decade over their span; after a drive step they add
    factor x d x step x sum(1 - exp(-t / tau)).
    """

    factor: float = 0.015  # per element (per time decade)
    time_constants: List[float] = field(default_factory=lambda: [0.1, 1.0, 10.0, 100.0])  # s


@dataclass
class PiezoConfig:
    """A piezo axis (``model: piezo``); the defaults are a piezo microgripper's jaw.

    drive u = integral of the saturated command, within +-``stroke`` of the
    start; quasi-static displacement q = d u - h + creep; displacement x
    from q through x'' = wn^2 (q - x) - 2 zeta wn x', wn = 2 pi ``natural_frequency``.
    """

    stroke: float = 400e-6  # m (rad for a rotary axis), largest |drive| from the start
    gain: float = 1.0  # d: displacement per drive, m/m
    natural_frequency: float = 800.0  # Hz, f_n
    damping_ratio: float = 0.1  # zeta
    hysteresis: HysteresisConfig = field(default_factory=HysteresisConfig)
    creep: CreepConfig = field(default_factory=CreepConfig)


def _stage_piezo() -> PiezoConfig:
    """A long-travel piezo XY flexure stage carrying the gripper, in closed loop: its resonance only (see above)."""
    return PiezoConfig(stroke=2e-3, natural_frequency=150.0, damping_ratio=0.05, hysteresis=HysteresisConfig(0.0, 600.0, 600.0), creep=CreepConfig(factor=0.0))


@dataclass
class GripperConfig:
    """Two-jaw microgripper with a plunger, seen from above (paper Fig. 2).

    The gripper centre is the point on the gripper axis midway between the jaws
    at their base; the tips' centre lies ``reach`` ahead of it along the axis.
    The camera images the top face of the gripper, ``thickness / 2`` above
    ``position[2]``.
    """

    position: List[float] = field(default_factory=lambda: [0.0, 0.6e-3, 5e-3])  # m
    angle: float = 0.0  # rad, rotation in the plane (x axis = gripper axis at 0)
    jaw_gap: float = 0.5e-3  # m, initial gap from each jaw's inner face to the axis
    plunger_position: float = 0.0  # m, plunger stroke, 0 = retracted
    reach: float = 4.0e-3  # m, gripper centre to tips' centre along the axis
    jaw_width: float = 40e-6  # m, across the axis
    tip_length: float = 200e-6  # m, along the axis; the contact pad at each jaw end
    jaw_length: float = 3.8e-3  # m, jaw bar behind the tip
    thickness: float = 0.34e-3  # m, out of plane
    plunger_width: float = 0.2e-3  # m
    plunger_length: float = 3.0e-3  # m
    plunger_setback: float = 0.6e-3  # m, retracted plunger face behind the tips' centre
    plunger_stroke: float = 1.2e-3  # m, largest plunger_position
    max_jaw_gap: float = 0.6e-3  # m, fully open
    friction: float = 0.3  # tip-object Coulomb friction coefficient
    # A piezo XY stage moves a few mm/s with a ms-scale lag; a piezo microgripper
    # jaw and plunger about a mm/s.
    stage: ActuatorConfig = field(default_factory=lambda: ActuatorConfig(5e-3, 5e-3, piezo=_stage_piezo()))
    rotation: ActuatorConfig = field(default_factory=lambda: ActuatorConfig(0.5, 5e-3))
    jaws: ActuatorConfig = field(default_factory=lambda: ActuatorConfig(1.5e-3, 2e-3))
    plunger: ActuatorConfig = field(default_factory=lambda: ActuatorConfig(2e-3, 2e-3))


@dataclass
class AdhesionConfig:
    """Tip-object adhesion: a pull-off force from a named contact model, a cohesive zone of ``range``."""

    # Contact model of the pull-off: jkr (1.5 pi R* w: soft, large bodies, Tabor parameter >> 1, as a
    # 500 um hydrogel or cell is) or dmt (2 pi R* w: stiff, small ones). Johnson, Kendall & Roberts,
    # Proc. R. Soc. A 324 (1971); Derjaguin, Muller & Toporov, J. Colloid Interface Sci. 53 (1975).
    model: str = "jkr"
    # J/m^2, work of adhesion w = 2 gamma. Van der Waals solids in air: 0.02-0.1 (Israelachvili,
    # Intermolecular and Surface Forces, 3rd ed. 2011, ch. 13); 0.02 is a polymer or hydrogel surface.
    work: float = 0.02
    # m, the tip's radius of curvature; None: a flat tip, R* = the object's radius.
    tip_radius: Optional[float] = None
    # m: the radius of a tip's edges (its corners seen from above). An object rolled onto an edge
    # touches it over a patch that small: the pull-off there is R_edge / R_object of the face's.
    edge_radius: float = 1e-6
    # m: the cohesive zone's opening (Dugdale): a surface pulled off at the pull-off force stays held
    # at it until this far apart, then lets go. Van der Waals forces between micro parts act below
    # ~100 nm (Fearing 1995, "Survey of sticking effects for micro parts handling", IROS).
    range: float = 100e-9
    variation: float = 0.1  # relative spread of the two tips' pull-off forces, drawn from the seed


@dataclass
class ViscoelasticConfig:
    """A Maxwell arm in parallel with the spring: a standard linear solid (0 stiffness: none)."""

    stiffness: float = 0.0  # N/m, the squeeze stiffness the arm adds at once (relaxes away)
    relaxation_time: float = 0.0  # s, the arm's stress relaxation time


@dataclass
class ObjectConfig:
    """Soft object: a massless viscoelastic disc on the substrate (mvsim/softobject.py)."""

    diameter: float = 500e-6  # m
    stiffness: float = 2.7778  # N/m, relaxed squeeze force per length change (paper Eq. 6-8)
    position: List[float] = field(default_factory=lambda: [5.2e-3, -0.2e-3, 5e-3])  # m
    # kg/m^3: with the diameter it gives the mass (65 ng for 500 um of water), which only the
    # validation reads: the object's inertial time is microseconds, and the model drops it.
    density: float = 1000.0
    # s, Kelvin-Voigt retardation time c/k: the dashpot force is relaxation_time x stiffness per m/s.
    relaxation_time: float = 0.5e-3
    viscoelastic: ViscoelasticConfig = field(default_factory=ViscoelasticConfig)
    substrate_friction: float = 2e-6  # N, Coulomb friction that keeps it in place
    adhesion: AdhesionConfig = field(default_factory=AdhesionConfig)


@dataclass
class PIDGains:
    """Controller gains; which apply depends on the controller type."""

    kp: float = 0.0
    ki: float = 0.0
    kd: float = 0.0


@dataclass
class GainOverrides:
    """Gains that replace the preset's, one by one; None keeps the preset's."""

    kp: Optional[float] = None
    ki: Optional[float] = None
    kd: Optional[float] = None


@dataclass
class ControllerStageConfig:
    """One stage's controller, chosen by name from the registry.

    ``presets`` maps a sample frequency in Hz (as a string key, e.g. "30") to
    gains, as the paper's app saves them; ``gains`` overrides single gains.
    """

    name: str = "p"
    presets: Dict[str, PIDGains] = field(default_factory=dict)
    gains: GainOverrides = field(default_factory=GainOverrides)
    output_limit: Optional[float] = None  # m/s; None = the actuator limit
    integral_separation: Optional[float] = None  # improved_pid: |error| below which the integral acts


@dataclass
class ControllerConfig:
    gripper: ControllerStageConfig = field(default_factory=ControllerStageConfig)
    jaw: ControllerStageConfig = field(default_factory=ControllerStageConfig)
    force: ControllerStageConfig = field(default_factory=ControllerStageConfig)


@dataclass
class TaskConfig:
    """Which job to run: episode, preview, calibration or stability."""

    name: str = "episode"


@dataclass
class SceneConfig:
    """Grey levels of the rendered top view (0-255): dark parts on a bright backlight."""

    background: int = 220
    object: int = 160
    gripper: int = 20
    plunger: int = 90
    # Polygon vertices of the drawn object outline: 96 biased the measured length by -0.17 um; 360 moved
    # the contact the images show by 0.009 um and the 10 Hz VBFM error by 0.02 uN (benchmarks/convergence.py).
    outline_vertices: int = 1440


@dataclass
class VisionConfig:
    """Image processing: crop, median filter, binarize, extract (paper Sec. 3.4-3.5).

    Thresholds are grey levels between the scene's levels: a jaw's core is
    darker than ``jaw_core_threshold``; a jaw edge is binarized at
    ``jaw_threshold`` (half way between jaw and background); the object is
    darker than ``object_threshold`` and lighter than ``plunger_threshold``.
    """

    gap_method: GapMethod = GapMethod.center_point
    jaw_core_threshold: int = 55
    jaw_threshold: int = 120
    plunger_threshold: int = 125
    object_threshold: int = 190
    filter_size: int = 3  # px, median filter aperture (1 = none)
    decimation: int = 4  # coarse search on every n-th pixel before refining at full resolution
    contact_clearance_px: float = 0.25  # px of background left between a jaw face and the object below which they touch


@dataclass
class GripperPositionConfig:
    """Stage 1: align the tips' centre on the object (paper Sec. 3.2)."""

    settle_band_px: float = 0.5  # px of the initial camera: the stage ends once inside for settle_time
    settle_time: float = 0.2  # s
    clearance: float = 50e-6  # m, kept between the tips and the object while approaching
    timeout: float = 5.0  # s


@dataclass
class CameraControlConfig:
    """Stage 2: zoom to camera.zoom (paper Sec. 3.3)."""

    duration: float = 0.2  # s, focal length and camera z move linearly over it


@dataclass
class JawPositionConfig:
    """Stage 3: close the jaws to contact (paper Sec. 3.4, Eq. 5)."""

    # m, set point of the nearer jaw's gap: contact. The P law approaches it geometrically, so the stage
    # ends once the images show contact or that gap is end_gap: short of contact by more than the
    # length's and the faces' measurement error (~0.1 um each), so no jaw presses the object first.
    target_gap: float = 0.0
    end_gap: float = 0.2e-6  # m
    timeout: float = 3.0  # s
    # The original generation (paper Table 3) instead: measure Lo on several frames, close fast,
    # then slowly, and stop once the measured G1 is no longer positive.
    mode: str = "single"  # "single" (new) or "two_state" (original)
    length_measurements: int = 1  # frames Lo is measured on (averaged)
    fast_velocity: float = 0.5e-3  # m/s, two_state: closing speed far from the object
    slow_gap: float = 60e-6  # m, two_state: G1 below which the jaws close slowly
    slow_velocity: float = 60e-6  # m/s, two_state


@dataclass
class ForceControlConfig:
    """Stage 4: regulate the VBFM force to reference_force (paper Sec. 3.5)."""

    band: float = 0.02  # relative settling band around reference_force
    settle_time: float = 0.5  # s inside the band (measured force) that ends the stage
    timeout: float = 5.0  # s


@dataclass
class HoldConfig:
    duration: float = 2.0  # s
    regulate: bool = True  # keep the force loop closed while holding


@dataclass
class ReleaseConfig:
    """Stage 6: open the jaws, push the object off with the plunger, retract it."""

    opening: float = 120e-6  # m, gap beyond the object length the jaws open to
    jaw_velocity: float = 0.2e-3  # m/s, slow enough that adhesion can drag the object along
    push_beyond: float = 100e-6  # m, plunger face past the tips' front
    plunger_velocity: float = 1e-3  # m/s while pushing
    timeout: float = 5.0  # s


@dataclass
class VBFMConfig:
    """Vision-based force measurement: F = slope * G2 + intercept (paper Eq. 6)."""

    calibration: str = "auto"  # "auto" (calibrate first), "paper" (Eq. 6) or a calibration.json path


@dataclass
class CalibrationConfig:
    """task=calibration: squeeze at a constant jaw velocity and fit the line."""

    jaw_velocity: float = 20e-6  # m/s per jaw
    approach_gap: float = 5e-6  # m, G1 at which constant-velocity closing begins
    squeeze: float = 0.8  # of the object's linear range


@dataclass
class StabilityConfig:
    """task=stability: repeated measurements of one scene (paper Fig. 9)."""

    repeats: int = 40
    noise_std: float = 2.0  # grey levels, used when camera.noise_std is 0


@dataclass
class RecordConfig:
    """What a run writes to MCAP."""

    images: str = "all"  # "all", "none", or n: every n-th frame


@dataclass
class FaultWindowConfig:
    """A fault active over [start, start + duration) s of simulated time; start None = never."""

    start: Optional[float] = None  # s
    duration: float = 0.0  # s


@dataclass
class ExposureFaultConfig(FaultWindowConfig):
    """The frame's light changes by ``factor`` (an exposure or illumination step)."""

    factor: float = 1.0


@dataclass
class ShiftFaultConfig(FaultWindowConfig):
    """The frame is displaced by ``offset`` (a knock to the camera mount)."""

    offset: List[float] = field(default_factory=lambda: [0.0, 0.0])  # [du, dv] px


@dataclass
class FaultsConfig:
    """Sensor faults between the camera and the vision; all off by default."""

    latency: int = 0  # periods a frame reaches the vision late
    drop_rate: float = 0.0  # probability that a frame is lost; the axes then hold still until the next one
    exposure: ExposureFaultConfig = field(default_factory=ExposureFaultConfig)
    stuck: FaultWindowConfig = field(default_factory=FaultWindowConfig)  # the camera repeats one frame
    shift: ShiftFaultConfig = field(default_factory=ShiftFaultConfig)


@dataclass
class PhysicsConfig:
    """Fixed physics step: a whole number of substeps per control period."""

    max_step: float = 5e-3  # s, largest physics step: converged to 2 % and better (benchmarks/convergence.py)


@dataclass
class Config:
    camera: CameraConfig = field(default_factory=CameraConfig)
    gripper: GripperConfig = field(default_factory=GripperConfig)
    object: ObjectConfig = field(default_factory=ObjectConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    task: TaskConfig = field(default_factory=TaskConfig)
    scene: SceneConfig = field(default_factory=SceneConfig)
    vision: VisionConfig = field(default_factory=VisionConfig)
    vbfm: VBFMConfig = field(default_factory=VBFMConfig)
    gripper_position: GripperPositionConfig = field(default_factory=GripperPositionConfig)
    camera_control: CameraControlConfig = field(default_factory=CameraControlConfig)
    jaw_position: JawPositionConfig = field(default_factory=JawPositionConfig)
    force_control: ForceControlConfig = field(default_factory=ForceControlConfig)
    hold: HoldConfig = field(default_factory=HoldConfig)
    release: ReleaseConfig = field(default_factory=ReleaseConfig)
    calibration: CalibrationConfig = field(default_factory=CalibrationConfig)
    stability: StabilityConfig = field(default_factory=StabilityConfig)
    record: RecordConfig = field(default_factory=RecordConfig)
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    faults: FaultsConfig = field(default_factory=FaultsConfig)
    sample_hz: float = 30.0  # Hz, control and camera sample frequency
    seed: int = 0
    label: str = ""  # free text that names the study a run belongs to, for the report (e.g. robustness)
    reference_force: float = 65e-6  # N
    stop_after: Optional[Stage] = None
    # What to do with a run directory that already holds a run (mvsim.rundir):
    overwrite: bool = False  # remove the old results first
    resume: bool = False  # keep a finished run with the same config, rerun anything else
    max_jobs: int = 5000  # a multirun that expands to more jobs is refused before it starts (mvsim.guard)


def register_configs() -> None:
    """Register the schemas (the whole tree and one per config group) and the ``mvsim_uid`` resolver.

    ``${mvsim_uid:}`` is six random hex digits, drawn once per composed config:
    the suffix that keeps run directories started in the same instant apart.
    """
    if not OmegaConf.has_resolver("mvsim_uid"):
        OmegaConf.register_new_resolver("mvsim_uid", lambda: secrets.token_hex(3), use_cache=True)
    cs = ConfigStore.instance()
    cs.store(name="mvsim_schema", node=Config)
    cs.store(group="camera", name="schema", node=CameraConfig)
    cs.store(group="gripper", name="schema", node=GripperConfig)
    cs.store(group="object", name="schema", node=ObjectConfig)
    cs.store(group="task", name="schema", node=TaskConfig)
    for stage in ("gripper", "jaw", "force"):
        cs.store(group=f"controller/{stage}", name="schema", node=ControllerStageConfig)
    # hydra/launcher=submitit_local|submitit_slurm: mvsim's launchers (after Hydra's plugin scan, which stores the plugin's)
    from mvsim import launchers

    launchers.register_configs()
