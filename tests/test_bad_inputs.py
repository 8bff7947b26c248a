"""Bad inputs, one table: every config key and every command says no in one line.

Each ``mvsim`` case runs the command in this process (``run_command``) and
asserts exit code 2, exactly one stderr line ``mvsim: error: ...`` naming the
expected key, no traceback and no result files in the run directory. The
other commands (``mvsim-report``, ``mvsim-check``, ``mvsim-playback``) are
called through their ``main(argv)``. ``{inputs}`` in a case is the directory
of bad input files the ``inputs`` fixture writes.
"""

from __future__ import annotations

import contextlib
import io
import json
import re
from pathlib import Path

import pytest
import yaml
from omegaconf import DictConfig, OmegaConf

from mvsim import reporting as report
from mvsim.data import playback
from mvsim.runner import check
from mvsim.runner.cli import run_command
from mvsim.runner.configure import _one_line
from mvsim.schema import Config
from mvsim.vision import vbfm

CAL = "vbfm.calibration={inputs}/cal"
DIR = "--config-dir {inputs}/conf"

# (command-line arguments, the key the error line names). Without a task= the case runs task=preview,
# so that a rule that stopped working shows quickly, as a finished preview.
CONFIG_CASES = [
    # -- camera
    ("camera.focal_length=0", "camera.focal_length"),
    ("camera.focal_length=nan", "camera.focal_length"),
    ("camera.focal_length=5", "camera.focal_length"),
    ("camera.focal_length=abc", "camera.focal_length"),
    ("camera.pixel_size=0", "camera.pixel_size"),
    ("camera.pixel_size=inf", "camera.pixel_size"),
    ("camera.resolution=[100000,100000]", "camera.resolution"),
    ("camera.resolution=[8,1000]", "camera.resolution[0]"),
    ("camera.resolution=[1000,-1]", "camera.resolution[1]"),
    ("camera.resolution=[1000]", "camera.resolution"),
    ("camera.resolution=[a,b]", "camera.resolution[0]"),
    ("camera.resolution=[1,2", "camera.resolution"),
    ("camera.principal_point=[1200,500]", "camera.principal_point"),
    ("camera.principal_point=[nan,500]", "camera.principal_point[0]"),
    ("camera.principal_point=[1,2,3]", "camera.principal_point"),
    ("camera.principal_point=[10,10]", "camera.principal_point"),
    ("camera.position=[5e-3,-0.2e-3,inf]", "camera.position[2]"),
    ("camera.position=[5e-3,-0.2e-3,4e-3]", "camera.position[2]"),
    ("camera.position=[2,0,0.05]", "camera.position[0]"),
    ("camera.position=[0,0]", "camera.position"),
    ("camera.position=[0.0,-0.2e-3,50e-3]", "camera.position"),
    ("camera.noise_std=-2", "camera.noise_std"),
    ("camera.noise_std=1e6", "camera.noise_std"),
    ("camera.noise_std=nan", "camera.noise_std"),
    ("camera.blur_sigma=1e6", "camera.blur_sigma"),
    ("camera.blur_sigma=-0.5", "camera.blur_sigma"),
    ("camera.zoom.focal_length=0", "camera.zoom.focal_length"),
    ("task=episode camera.zoom.focal_length=0.06", "camera.zoom.focal_length"),
    ("camera.zoom.distance=0", "camera.zoom.distance"),
    ("camera.zoom.distance=1e3", "camera.zoom.distance"),
    ("task=episode camera.zoom.distance=0.01", "camera.zoom.distance"),
    ("camera.zoom.focus_distance=-1", "camera.zoom.focus_distance"),
    # -- camera sensor, lens and light (issue 10)
    ("camera.sensor.model=cmos", "camera.sensor.model"),
    ("camera.sensor.full_well=0", "camera.sensor.full_well"),
    ("camera.sensor.read_noise=-1", "camera.sensor.read_noise"),
    ("camera.sensor.bit_depth=4", "camera.sensor.bit_depth"),
    ("camera.sensor.bit_depth=24", "camera.sensor.bit_depth"),
    ("camera.sensor.gain=0", "camera.sensor.gain"),
    ("camera.sensor.exposure=-0.5", "camera.sensor.exposure"),
    ("camera.sensor.exposure=nan", "camera.sensor.exposure"),
    ("camera.optics.f_number=0.1", "camera.optics.f_number"),
    ("camera.optics.f_number=1e3", "camera.optics.f_number"),
    ("camera.optics.focus_distance=0", "camera.optics.focus_distance"),
    ("camera.optics.wavelength=1e-3", "camera.optics.wavelength"),
    ("camera.optics.focus_distance=0.045", "camera.optics.focus_distance"),
    ("camera.zoom.focus_distance=0.04", "camera.zoom.focus_distance"),
    ("camera=microscope camera.sensor.gain=4", "camera.sensor.gain"),
    ("task=episode camera=microscope camera.optics.focus_distance=0.002", "camera.optics.focus_distance"),
    # -- moving objects, the medium, tracking (issue 27)
    ("object.motion.model=vortex", "object.motion.model"),
    ("object.motion.velocity=[1.0,0.0]", "object.motion.velocity"),
    ("object.motion.velocity=[0.0]", "object.motion.velocity"),
    ("object.motion.max_velocity=-1", "object.motion.max_velocity"),
    ("object.motion.channel_centre=nan", "object.motion.channel_centre"),
    ("object.motion.channel_width=0", "object.motion.channel_width"),
    ("object.motion.amplitude=-1e-5", "object.motion.amplitude"),
    ("object.motion.frequency=20", "object.motion.frequency"),
    ("object.motion.model=oscillation object.motion.amplitude=1e-3 object.motion.frequency=10", "object.motion.amplitude"),
    ("object.motion.direction=inf", "object.motion.direction"),
    ("object.motion.thermal=maybe", "object.motion.thermal"),
    ("medium.viscosity=0", "medium.viscosity"),
    ("medium.name=sea.water", "medium.name"),
    ("medium.temperature=1000", "medium.temperature"),
    ("medium.adhesion_factor=2", "medium.adhesion_factor"),
    ("object.tip_friction=-0.1", "object.tip_friction"),
    ("gripper_position.predictor=oracle", "gripper_position.predictor"),
    ("camera_control.tracking=maybe", "camera_control.tracking"),
    ("gripper_position.acceleration_noise=0", "gripper_position.acceleration_noise"),
    ("gripper_position.measurement_noise=-1", "gripper_position.measurement_noise"),
    # -- pick and place (issue 27)
    ("object.max_force=0", "object.max_force"),
    ("place.position=[5e-3]", "place.position"),
    ("task=pick_place object.tip_friction=0.3 place.position=[5.6e-3,-0.2e-3]", "place.position"),
    ("place.max_velocity=-1", "place.max_velocity"),
    ("place.band_px=0", "place.band_px"),
    ("place.settle_time=1e3", "place.settle_time"),
    ("place.timeout=0", "place.timeout"),
    ("place.angle=4", "place.angle"),
    ("place.angle=0.45 gripper.angle=-0.2", "place.angle"),
    ("place.angle_band=0", "place.angle_band"),
    ("place.angular_gain=-1", "place.angular_gain"),
    ("task=pick_place", "object.tip_friction"),
    ("stop_after=transport", "stop_after"),
    # -- autofocus (issue 27)
    ("camera.autofocus.method=sweep", "camera.autofocus.method"),
    ("camera=microscope camera.autofocus.method=spiral", "camera.autofocus.method"),
    ("camera=microscope camera.autofocus.measure=entropy", "camera.autofocus.measure"),
    ("camera=microscope camera.autofocus.start_offset=0.01", "camera.autofocus.start_offset"),
    ("camera.autofocus.start_offset=1e-4", "camera.autofocus.start_offset"),
    ("camera=microscope camera.autofocus.range=0", "camera.autofocus.range"),
    ("camera=microscope camera.autofocus.steps=2", "camera.autofocus.steps"),
    ("camera=microscope camera.autofocus.step=-1e-4", "camera.autofocus.step"),
    ("camera=microscope camera.autofocus.tolerance=1e-3", "camera.autofocus.tolerance"),
    ("camera=microscope camera.autofocus.max_frames=0", "camera.autofocus.max_frames"),
    ("camera=microscope camera.autofocus.method=sweep camera.autofocus.max_frames=5", "camera.autofocus.max_frames"),
    ("camera.illumination.vignetting=-0.1", "camera.illumination.vignetting"),
    ("camera.illumination.vignetting=0.95", "camera.illumination.vignetting"),
    ("camera.illumination.gradient=2", "camera.illumination.gradient"),
    ("camera.illumination.vignetting=0.9 camera.illumination.gradient=0.5", "camera.illumination.vignetting"),
    # -- faults
    ("faults.latency=-1", "faults.latency"),
    ("faults.latency=1000", "faults.latency"),
    ("faults.drop_rate=1", "faults.drop_rate"),
    ("faults.drop_rate=-0.1", "faults.drop_rate"),
    ("faults.exposure.start=-1", "faults.exposure.start"),
    ("faults.exposure.factor=0", "faults.exposure.factor"),
    ("faults.stuck.duration=-1", "faults.stuck.duration"),
    ("faults.exposure.duration=nan", "faults.exposure.duration"),
    ("faults.stuck.start=-2", "faults.stuck.start"),
    ("faults.shift.start=1e9", "faults.shift.start"),
    ("faults.shift.duration=-1", "faults.shift.duration"),
    ("label=" + "x" * 200, "label"),
    ("faults.shift.offset=[1e4,0]", "faults.shift.offset[0]"),
    ("faults.shift.offset=[1]", "faults.shift.offset"),
    # -- gripper
    ("gripper.position=[0,0.6e-3]", "gripper.position"),
    ("gripper.position=[nan,0.6e-3,5e-3]", "gripper.position[0]"),
    ("gripper.position=[0,0.6e-3,100]", "gripper.position[2]"),
    ("gripper.position=[-3e-3,0.6e-3,5e-3]", "gripper.position"),
    ("gripper.angle=nan", "gripper.angle"),
    ("gripper.angle=100", "gripper.angle"),
    ("gripper.angle=3", "gripper.angle"),
    ("gripper.jaw_gap=0.2e-3", "gripper.jaw_gap"),
    ("gripper.jaw_gap=0.59e-3 gripper.max_jaw_gap=0.55e-3", "gripper.jaw_gap"),
    ("gripper.jaw_gap=-1", "gripper.jaw_gap"),
    ("gripper.plunger_position=5e-3", "gripper.plunger_position"),
    ("gripper.plunger_position=1.1e-3 gripper.plunger_stroke=1e-3", "gripper.plunger_position"),
    ("gripper.plunger_position=-1e-3", "gripper.plunger_position"),
    ("gripper.reach=0", "gripper.reach"),
    ("gripper.reach=1e-3", "gripper.reach"),
    ("gripper.jaw_width=0", "gripper.jaw_width"),
    ("gripper.jaw_width=1", "gripper.jaw_width"),
    ("gripper.tip_length=0", "gripper.tip_length"),
    ("gripper.tip_length=nan", "gripper.tip_length"),
    ("gripper.jaw_length=-1", "gripper.jaw_length"),
    ("gripper.thickness=0", "gripper.thickness"),
    ("gripper.thickness=1e-4 object.position=[5.2e-3,-0.2e-3,5.1e-3]", "object.position[2]"),
    ("gripper.plunger_width=0", "gripper.plunger_width"),
    ("gripper.plunger_width=0.48e-3", "gripper.plunger_width"),
    ("gripper.plunger_length=0", "gripper.plunger_length"),
    ("gripper.plunger_length=inf", "gripper.plunger_length"),
    ("gripper.plunger_setback=-1e-3", "gripper.plunger_setback"),
    ("gripper.plunger_setback=1.1e-3", "gripper.plunger_setback"),
    ("gripper.plunger_stroke=0", "gripper.plunger_stroke"),
    ("gripper.plunger_stroke=0.7e-3", "gripper.plunger_stroke"),
    ("gripper.max_jaw_gap=0.4e-3", "gripper.max_jaw_gap"),
    ("gripper.max_jaw_gap=0", "gripper.max_jaw_gap"),
    ("gripper.friction=-0.1", "gripper.friction"),
    ("gripper.friction=100", "gripper.friction"),
    ("gripper.stage.max_velocity=0", "gripper.stage.max_velocity"),
    ("gripper.stage.max_velocity=10", "gripper.stage.max_velocity"),
    ("gripper.stage.time_constant=-1", "gripper.stage.time_constant"),
    ("gripper.stage.time_constant=100", "gripper.stage.time_constant"),
    ("gripper.rotation.max_velocity=0", "gripper.rotation.max_velocity"),
    ("gripper.rotation.max_velocity=1e4", "gripper.rotation.max_velocity"),
    ("gripper.rotation.time_constant=nan", "gripper.rotation.time_constant"),
    ("gripper.jaws.max_velocity=-1", "gripper.jaws.max_velocity"),
    ("gripper.jaws.time_constant=-1e-3", "gripper.jaws.time_constant"),
    ("gripper.plunger.max_velocity=0", "gripper.plunger.max_velocity"),
    ("gripper.plunger.time_constant=20", "gripper.plunger.time_constant"),
    # -- actuator models (mvsim.sim.actuators): every piezo key is checked, whatever the model
    ("gripper.jaws.model=pzt", "gripper.jaws.model"),
    ("gripper.jaws.piezo.stroke=0", "gripper.jaws.piezo.stroke"),
    ("gripper.rotation.piezo.stroke=10", "gripper.rotation.piezo.stroke"),
    ("gripper.jaws.piezo.gain=-1", "gripper.jaws.piezo.gain"),
    ("gripper.jaws.piezo.natural_frequency=0", "gripper.jaws.piezo.natural_frequency"),
    ("gripper.stage.piezo.natural_frequency=inf", "gripper.stage.piezo.natural_frequency"),
    ("gripper.jaws.piezo.damping_ratio=0", "gripper.jaws.piezo.damping_ratio"),
    ("gripper.plunger.piezo.damping_ratio=-0.1", "gripper.plunger.piezo.damping_ratio"),
    ("gripper.jaws.piezo.hysteresis.alpha=1.5", "gripper.jaws.piezo.hysteresis.alpha"),
    ("gripper.jaws.piezo.hysteresis.alpha=-0.1", "gripper.jaws.piezo.hysteresis.alpha"),
    ("gripper.jaws.piezo.hysteresis.beta=0", "gripper.jaws.piezo.hysteresis.beta"),
    ("gripper.jaws.piezo.hysteresis.gamma=5000", "gripper.jaws.piezo.hysteresis.gamma"),  # unbounded loop
    ("gripper.jaws.piezo.hysteresis.gamma=-2000", "gripper.jaws.piezo.hysteresis.gamma"),  # moves against its drive
    ("gripper.stage.piezo.hysteresis.alpha=0.9 gripper.stage.piezo.hysteresis.gamma=0", "gripper.stage.piezo.hysteresis.alpha"),
    ("gripper.jaws.piezo.creep.factor=-0.01", "gripper.jaws.piezo.creep.factor"),
    ("gripper.jaws.piezo.creep.factor=1", "gripper.jaws.piezo.creep.factor"),
    ("gripper.jaws.piezo.creep.time_constants=[0.1,0]", "gripper.jaws.piezo.creep.time_constants[1]"),
    ("gripper.jaws.piezo.creep.time_constants=[1,1,1,1,1,1,1,1,1]", "gripper.jaws.piezo.creep.time_constants"),
    ("actuator=piezo gripper.jaws.piezo.stroke=100e-6", "gripper.jaws.piezo.stroke"),
    ("actuator=piezo gripper.stage.piezo.stroke=0.5e-3", "gripper.stage.piezo.stroke"),
    # -- object
    ("object.diameter=2", "object.diameter"),
    ("object.diameter=2e-3", "object.diameter"),
    ("object.diameter=-5e-4", "object.diameter"),
    ("object.stiffness=0", "object.stiffness"),
    ("object.stiffness=0.5", "object.stiffness"),
    ("object.stiffness=1e9", "object.stiffness"),
    ("object.position=[5.2e-3,-0.2e-3,7e-3]", "object.position[2]"),
    ("object.position=[50e-3,-0.2e-3,5e-3]", "object.position"),
    ("object.position=[0.5,-0.2e-3,5e-3]", "object.position"),
    ("object.position=[nan,0,5e-3]", "object.position[0]"),
    ("object.position=[1,2]", "object.position"),
    ("object.relaxation_time=-1", "object.relaxation_time"),
    ("object.relaxation_time=100", "object.relaxation_time"),
    # the massless object's inertia would act on a time scale the run resolves
    ("object.relaxation_time=1e-5", "object.relaxation_time"),
    ("object.density=30000 object.diameter=2e-3 object.relaxation_time=0", "object.density"),
    ("object.density=0", "object.density"),
    ("object.density=1e6", "object.density"),
    ("object.viscoelastic.stiffness=-1", "object.viscoelastic.stiffness"),
    ("object.viscoelastic.stiffness=1e9", "object.viscoelastic.stiffness"),
    ("object.viscoelastic.relaxation_time=-1", "object.viscoelastic.relaxation_time"),
    ("object.viscoelastic.relaxation_time=1e5", "object.viscoelastic.relaxation_time"),
    ("object.substrate_friction=-1e-6", "object.substrate_friction"),
    ("object.substrate_friction=5", "object.substrate_friction"),
    ("max_jobs=0", "max_jobs"),
    ("max_jobs=1e9", "max_jobs"),
    ("object.adhesion.model=hamaker", "object.adhesion.model"),
    ("object.adhesion.work=-1", "object.adhesion.work"),
    ("object.adhesion.work=100", "object.adhesion.work"),
    ("object.adhesion.tip_radius=0", "object.adhesion.tip_radius"),
    ("object.adhesion.edge_radius=0", "object.adhesion.edge_radius"),
    ("object.adhesion.edge_radius=nan", "object.adhesion.edge_radius"),
    ("object.adhesion.range=1e-10", "object.adhesion.range"),
    ("object.adhesion.range=1", "object.adhesion.range"),
    ("object.adhesion.variation=1", "object.adhesion.variation"),
    ("object.adhesion.variation=-0.1", "object.adhesion.variation"),
    ("object.adhesion.variation=nan", "object.adhesion.variation"),
    # -- controllers
    ("controller.gripper.name=pid", "controller.gripper.name"),
    ("controller.jaw.name=pi", "controller.jaw.name"),
    ("controller.force.name=pid", "controller.force.name"),
    ("controller.gripper.presets.10.ki=nan", "controller.gripper.presets.10.ki"),
    ("controller.gripper.presets.30.kp=-1", "controller.gripper.presets.30.kp"),
    ("controller.jaw.presets.20.kd=1e9", "controller.jaw.presets.20.kd"),
    ("controller.force.presets.30.kp=-1", "controller.force.presets.30.kp"),
    ("controller.force.presets.30.kp=nan", "controller.force.presets.30.kp"),
    ("controller.force.presets.30.kp=abc", "controller.force.presets.30.kp"),
    ("controller.force.presets={{abc:{{kp:1}}}}", "controller.force.presets"),
    ("+controller.jaw.presets.abc.kp=1", "controller.jaw.presets.abc"),
    (f"{DIR} controller/force=badkeys", "controller.force.presets"),
    (f"{DIR} controller/gripper=tooslow", "controller.gripper.presets"),
    ("controller.gripper.gains.kp=-1", "controller.gripper.gains.kp"),
    ("controller.gripper.gains.ki=nan", "controller.gripper.gains.ki"),
    ("controller.gripper.gains.kd=1e9", "controller.gripper.gains.kd"),
    ("controller.jaw.gains.kp=inf", "controller.jaw.gains.kp"),
    ("controller.jaw.gains.ki=-1", "controller.jaw.gains.ki"),
    ("controller.jaw.gains.kd=-1", "controller.jaw.gains.kd"),
    ("controller.force.gains.kp=-1", "controller.force.gains.kp"),
    ("controller.force.gains.ki=-0.5", "controller.force.gains.ki"),
    ("controller.force.gains.kd=nan", "controller.force.gains.kd"),
    ("controller.gripper.output_limit=0", "controller.gripper.output_limit"),
    ("controller.jaw.output_limit=-1", "controller.jaw.output_limit"),
    ("controller.force.output_limit=100", "controller.force.output_limit"),
    ("controller.gripper.integral_separation=-1", "controller.gripper.integral_separation"),
    ("controller.jaw.integral_separation=0", "controller.jaw.integral_separation"),
    ("controller.force.integral_separation=nan", "controller.force.integral_separation"),
    # -- task
    ("task.name=foo", "task.name"),
    ("task=nothing", "task"),
    # -- scene and vision: grey levels in the order mvsim.vision.pipeline relies on
    ("scene.background=300", "scene.background"),
    ("scene.background=150", "scene.background"),
    ("scene.object=300", "scene.object"),
    ("scene.object=100", "scene.object"),
    ("scene.object=200", "scene.object"),
    ("scene.gripper=-5", "scene.gripper"),
    ("scene.gripper=60", "scene.gripper"),
    ("scene.plunger=256", "scene.plunger"),
    ("scene.plunger=50", "scene.plunger"),
    ("scene.plunger=130", "scene.plunger"),
    ("scene.outline_vertices=8", "scene.outline_vertices"),
    ("scene.outline_vertices=100000000", "scene.outline_vertices"),
    ("vision.gap_method=foo", "vision.gap_method"),
    ("vision.jaw_core_threshold=300", "vision.jaw_core_threshold"),
    ("vision.jaw_core_threshold=10", "vision.jaw_core_threshold"),
    ("vision.jaw_core_threshold=100", "vision.jaw_core_threshold"),
    ("vision.jaw_threshold=-1", "vision.jaw_threshold"),
    ("vision.jaw_threshold=50", "vision.jaw_threshold"),
    ("vision.jaw_threshold=170", "vision.jaw_threshold"),
    ("vision.plunger_threshold=80", "vision.plunger_threshold"),
    ("vision.plunger_threshold=170", "vision.plunger_threshold"),
    ("vision.plunger_threshold=999", "vision.plunger_threshold"),
    ("vision.object_threshold=150", "vision.object_threshold"),
    ("vision.object_threshold=230", "vision.object_threshold"),
    ("vision.object_threshold=-3", "vision.object_threshold"),
    ("vision.filter_size=2", "vision.filter_size"),
    ("vision.filter_size=0", "vision.filter_size"),
    ("vision.filter_size=99", "vision.filter_size"),
    ("vision.decimation=0", "vision.decimation"),
    ("vision.decimation=100", "vision.decimation"),
    ("vision.contact_clearance_px=-0.5", "vision.contact_clearance_px"),
    ("vision.contact_clearance_px=100", "vision.contact_clearance_px"),
    ("vision.contact_clearance_px=nan", "vision.contact_clearance_px"),
    ("vision.axis_frames=-1", "vision.axis_frames"),
    ("vision.axis_frames=100000", "vision.axis_frames"),
    # -- VBFM calibration files
    ("vbfm.calibration=/nonexistent/calibration.json", "vbfm.calibration"),
    ("vbfm.calibration={inputs}", "vbfm.calibration"),
    (f"{CAL}/empty.json", "vbfm.calibration"),
    (f"{CAL}/truncated.json", "vbfm.calibration"),
    (f"{CAL}/not_json.json", "vbfm.calibration"),
    (f"{CAL}/list.json", "vbfm.calibration"),
    (f"{CAL}/missing_r2.json", "vbfm.calibration"),
    (f"{CAL}/strings.json", "vbfm.calibration"),
    (f"{CAL}/slope_positive.json", "vbfm.calibration"),
    (f"{CAL}/slope_nan.json", "vbfm.calibration"),
    (f"{CAL}/slope_null.json", "vbfm.calibration"),
    (f"{CAL}/intercept_negative.json", "vbfm.calibration"),
    (f"{CAL}/r2_two.json", "vbfm.calibration"),
    (f"{CAL}/n_points_negative.json", "vbfm.calibration"),
    (f"{CAL}/velocity_negative.json", "vbfm.calibration"),
    # -- stages
    ("gripper_position.settle_band_px=0", "gripper_position.settle_band_px"),
    ("gripper_position.settle_band_px=1e4", "gripper_position.settle_band_px"),
    ("gripper_position.settle_time=0", "gripper_position.settle_time"),
    ("gripper_position.settle_time=6", "gripper_position.settle_time"),
    ("gripper_position.clearance=-1e-6", "gripper_position.clearance"),
    ("gripper_position.clearance=1", "gripper_position.clearance"),
    ("gripper_position.timeout=-1", "gripper_position.timeout"),
    ("gripper_position.timeout=1e9", "gripper_position.timeout"),
    ("gripper_position.timeout=0.1", "gripper_position.timeout"),
    ("camera_control.duration=0", "camera_control.duration"),
    ("camera_control.duration=1e9", "camera_control.duration"),
    ("jaw_position.target_gap=1", "jaw_position.target_gap"),
    ("jaw_position.target_gap=1e-6", "jaw_position.target_gap"),
    ("jaw_position.target_gap=-1", "jaw_position.target_gap"),
    ("jaw_position.target_gap=-0.3e-3", "jaw_position.target_gap"),
    ("jaw_position.end_gap=-1e-6", "jaw_position.end_gap"),
    ("jaw_position.end_gap=0", "jaw_position.end_gap"),
    ("jaw_position.end_gap=1", "jaw_position.end_gap"),
    ("jaw_position.timeout=0", "jaw_position.timeout"),
    ("jaw_position.timeout=1e9", "jaw_position.timeout"),
    ("jaw_position.mode=fast", "jaw_position.mode"),
    ("jaw_position.length_measurements=0", "jaw_position.length_measurements"),
    ("jaw_position.length_measurements=100000", "jaw_position.length_measurements"),
    ("jaw_position.fast_velocity=0", "jaw_position.fast_velocity"),
    ("jaw_position.fast_velocity=1e-5", "jaw_position.fast_velocity"),
    ("jaw_position.slow_gap=-1e-6", "jaw_position.slow_gap"),
    ("jaw_position.slow_gap=1", "jaw_position.slow_gap"),
    ("jaw_position.slow_velocity=-1", "jaw_position.slow_velocity"),
    ("jaw_position.slow_velocity=1e-3", "jaw_position.slow_velocity"),
    ("force_control.band=-1", "force_control.band"),
    ("force_control.band=1", "force_control.band"),
    ("force_control.band=nan", "force_control.band"),
    ("force_control.settle_time=0", "force_control.settle_time"),
    ("force_control.settle_time=6", "force_control.settle_time"),
    ("force_control.timeout=-5", "force_control.timeout"),
    ("force_control.timeout=1e9", "force_control.timeout"),
    ("force_control.timeout=0.3", "force_control.timeout"),
    ("hold.duration=1e9", "hold.duration"),
    ("hold.duration=0", "hold.duration"),
    ("hold.regulate=maybe", "hold.regulate"),
    ("release.opening=0", "release.opening"),
    ("release.opening=1e-3", "release.opening"),
    ("release.jaw_velocity=0", "release.jaw_velocity"),
    ("release.jaw_velocity=10", "release.jaw_velocity"),
    ("release.push_beyond=0", "release.push_beyond"),
    ("release.push_beyond=1e-3", "release.push_beyond"),
    ("release.plunger_velocity=-1e-3", "release.plunger_velocity"),
    ("release.timeout=-1", "release.timeout"),
    ("release.timeout=1e9", "release.timeout"),
    ("medium.density=-1", "medium.density"),
    ("release.method=shake", "release.method"),
    ("release.vibration_amplitude=0", "release.vibration_amplitude"),
    ("release.vibration_amplitude=1e-3", "release.vibration_amplitude"),
    ("release.vibration_frequency=-5e3", "release.vibration_frequency"),
    ("release.vibration_frequency=1e9", "release.vibration_frequency"),
    # -- calibration, stability, record, physics
    ("calibration.jaw_velocity=1e-12", "calibration.jaw_velocity"),
    ("calibration.jaw_velocity=10", "calibration.jaw_velocity"),
    ("calibration.approach_gap=0", "calibration.approach_gap"),
    ("calibration.approach_gap=1", "calibration.approach_gap"),
    ("calibration.squeeze=0", "calibration.squeeze"),
    ("calibration.squeeze=1.5", "calibration.squeeze"),
    ("stability.repeats=100000000", "stability.repeats"),
    ("stability.repeats=1", "stability.repeats"),
    ("stability.noise_std=-1", "stability.noise_std"),
    ("stability.noise_std=1e3", "stability.noise_std"),
    ("record.images=0", "record.images"),
    ("record.images=abc", "record.images"),
    ("record.images=10000000", "record.images"),
    ("physics.max_step=1e-12", "physics.max_step"),
    ("physics.max_step=0", "physics.max_step"),
    ("physics.max_step=10", "physics.max_step"),
    # -- top level
    ("sample_hz=0.001", "sample_hz"),
    ("sample_hz=0", "sample_hz"),
    ("sample_hz=1500", "sample_hz"),
    ("sample_hz=nan", "sample_hz"),
    ("sample_hz=abc", "sample_hz"),
    ("seed=-1", "seed"),
    ("seed=1.5", "seed"),
    ("seed=100000000000000000000", "seed"),
    ("reference_force=-1e-6", "reference_force"),
    ("reference_force=150e-6", "reference_force"),
    ("reference_force=10", "reference_force"),
    ("reference_force=nan", "reference_force"),
    ("stop_after=nowhere", "stop_after"),
    ("overwrite=maybe", "overwrite"),
    ("resume=maybe", "resume"),
    # -- the work a run asks for, estimated from its longest possible stages
    ("task=episode hold.duration=600 sample_hz=1000", "hold.duration"),
    ("task=episode release.timeout=600 sample_hz=1000", "release.timeout"),
    ("task=episode hold.duration=600 physics.max_step=1e-6", "physics.max_step"),
    ("task=episode camera.resolution=[4000,4000] sample_hz=200", "camera.resolution"),
    ("task=calibration calibration.jaw_velocity=1e-7 sample_hz=1000", "calibration.jaw_velocity"),
    ("task=stability stability.repeats=10000 camera.resolution=[4000,4000]", "stability.repeats"),
]
# The jaws' actuator keys are in the table above; every other axis has the same keys: one bad value each.
_ACTUATOR_CASES = [
    ("model", "1", ""),
    ("piezo.stroke", "-1e-3", ""),
    ("piezo.gain", "100", ""),
    ("piezo.natural_frequency", "-10", ""),
    ("piezo.damping_ratio", "nan", ""),
    ("piezo.hysteresis.alpha", "2", ""),
    ("piezo.hysteresis.beta", "-1", ""),
    ("piezo.hysteresis.gamma", "1e12", ""),
    ("piezo.creep.factor", "0.5", ""),
    ("piezo.creep.time_constants", "[1e9]", "[0]"),
]
CONFIG_CASES += [(f"gripper.{axis}.{key}={value}", f"gripper.{axis}.{key}{index}") for axis in ("stage", "rotation", "plunger") for key, value, index in _ACTUATOR_CASES]

# Command-line and config-file errors that are no value of a key.
COMMAND_CASES = [
    ("+typo=1", "typo"),
    ("+camera.bogus=1", "camera.bogus"),
    ("controller/force=nothing", "controller.force"),
    ("camera=nothing", "camera"),
    ("actuator=nothing", "actuator"),
    ("experiment=nothing", "experiment"),
    ("hold=3", "hold"),
    ("camera.position=(1,2)", "camera.position"),
    ("+hydra.callbacks.evil._target_=os.system", "hydra.callbacks.evil"),
    ("+hydra.job.env_set.LD_PRELOAD=x", "hydra.job.env_set.LD_PRELOAD"),
    (f"{DIR} experiment=bad_value", "hold.duration"),
    (f"{DIR} experiment=bad_key", "hold.durationx"),
    (f"{DIR} experiment=a_list", "experiment/a_list"),
    (f"{DIR} experiment=bad_presets", "controller.jaw.presets"),
]

# Found by this table and fixed in mvsim.runner.cli and mvsim.runner.guard: broken YAML, an override of the wrong kind, a key inside a preset.
KNOWN = [
    pytest.param(f"{DIR} experiment=bad_yaml", "bad_yaml.yaml: line 4"),
    pytest.param(f"{DIR} experiment=tab", "tab.yaml: line 3"),
    pytest.param("=3", "override"),
    pytest.param("+controller.force.presets.30.foo=1", "controller.force.presets.30.foo"),
]


def _case_id(args: str) -> str:
    return re.sub(r"[^\w.-]+", "_", args.replace("{inputs}", ""))[:80].strip("_")


# -- input files --------------------------------------------------------------------------------
GOOD_CAL = {"slope_N_per_m": -2.7778, "intercept_N": 0.0013889, "r2": 1.0, "n_points": 24, "jaw_velocity_m_per_s": 2e-5}
CAL_FILES = {
    "empty.json": "",
    "truncated.json": '{"slope_N_per_m": -2.7778, "intercept_N": 0.00',
    "not_json.json": "slope = -2.7778\n",
    "list.json": "[-2.7778, 0.0013889, 1.0, 24]",
    "missing_r2.json": json.dumps({k: v for k, v in GOOD_CAL.items() if k != "r2"}),
    "strings.json": json.dumps({k: str(v) for k, v in GOOD_CAL.items()}),
    "slope_positive.json": json.dumps({**GOOD_CAL, "slope_N_per_m": 2.7}),
    "slope_nan.json": json.dumps({**GOOD_CAL, "slope_N_per_m": float("nan")}),
    "slope_null.json": json.dumps({**GOOD_CAL, "slope_N_per_m": None}),
    "intercept_negative.json": json.dumps({**GOOD_CAL, "intercept_N": -1e-3}),
    "r2_two.json": json.dumps({**GOOD_CAL, "r2": 2.0}),
    "n_points_negative.json": json.dumps({**GOOD_CAL, "n_points": -1}),
    "velocity_negative.json": json.dumps({**GOOD_CAL, "jaw_velocity_m_per_s": -1e-5}),
}
# What each bad calibration file's error names (vbfm.load).
CAL_FIELDS = {
    "empty.json": "empty",
    "truncated.json": "JSON",
    "not_json.json": "JSON",
    "list.json": "JSON object",
    "missing_r2.json": "r2",
    "strings.json": "slope_N_per_m",
    "slope_positive.json": "slope_N_per_m must be < 0",
    "slope_nan.json": "slope_N_per_m",
    "slope_null.json": "slope_N_per_m",
    "intercept_negative.json": "intercept_N",
    "r2_two.json": "r2",
    "n_points_negative.json": "n_points",
    "velocity_negative.json": "jaw_velocity_m_per_s",
}
CONF_FILES = {
    "experiment/bad_yaml.yaml": "# @package _global_\nhold:\n  duration: [1, 2\n",
    "experiment/tab.yaml": "# @package _global_\nhold:\n\tduration: 1\n",
    "experiment/bad_value.yaml": "# @package _global_\nhold:\n  duration: abc\n",
    "experiment/bad_key.yaml": "# @package _global_\nhold:\n  durationx: 1\n",
    "experiment/a_list.yaml": "- hold.duration=1\n",
    "experiment/bad_presets.yaml": "# @package _global_\ncontroller:\n  jaw:\n    presets:\n      fast: {kp: 6, ki: 0, kd: 0}\n",
    "controller/force/badkeys.yaml": "defaults:\n  - schema\n  - _self_\nname: p\npresets:\n  abc: {kp: 1, ki: 0, kd: 0}\n",
    "controller/gripper/tooslow.yaml": "defaults:\n  - schema\n  - _self_\nname: p\npresets:\n  \"0.01\": {kp: 1, ki: 0, kd: 0}\n",
}
THRESHOLD_FILES = {
    "list.yaml": "- completed\n- release.detached\n",
    "scalar.yaml": "4\n",
    "max_abc.yaml": "force_control.max_force_error_uN: {max: abc}\n",
    "min_bool.yaml": "force_control.max_force_error_uN: {min: true}\n",
    "min_above_max.yaml": "force_control.max_force_error_uN: {min: 5, max: 4}\n",
    "unknown_rule.yaml": "force_control.max_force_error_uN: {below: 4}\n",
    "empty_bound.yaml": "completed: {}\n",
    "bound_number.yaml": "completed: 4\n",
    "equals_list.yaml": "completed: {equals: [1, 2]}\n",
    "invalid.yaml": "completed: {equals: true\n",
    "max_nan.yaml": "force_control.max_force_error_uN: {max: .nan}\n",
}


@pytest.fixture(scope="module")
def inputs(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("inputs")
    for group, files in (("cal", CAL_FILES), ("conf", CONF_FILES), ("thresholds", THRESHOLD_FILES)):
        for name, text in files.items():
            path = root / group / name
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
    (root / "runs" / "empty").mkdir(parents=True)
    return root


# -- running a command in this process ------------------------------------------------------------
def _call(main, argv: list[str]) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of ``main(argv)``; SystemExit counts as its code."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:
            code = exc.code
    return code, out.getvalue(), err.getvalue()


def _assert_one_line(code, err: str, prefix: str, expected: str) -> str:
    assert "Traceback" not in err, err
    assert code == 2, err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(prefix), lines[0]
    assert expected in lines[0], lines[0]
    return lines[0]


FORBIDDEN = ("metrics.json", "state.mcap", "images.mcap", "preview.png", "calibration.json", "calibration.png")


def _mvsim_rejects(args: str, key: str, inputs: Path, tmp_path: Path) -> str:
    argv = args.format(inputs=inputs).split()
    if not any(a.startswith(("task=", "experiment=")) for a in argv):
        argv.append("task=preview")
    run_dir = tmp_path / _case_id(args)
    code, _, err = _call(run_command, [*argv, f"hydra.run.dir={run_dir}"])
    line = _assert_one_line(code, err, "mvsim: error: ", key)
    if run_dir.exists():
        present = [p.name for p in run_dir.iterdir() if p.name in FORBIDDEN or p.name.endswith(".part")]
        assert not present, present
        status = run_dir / "status.json"
        if status.exists():
            assert json.loads(status.read_text())["status"] == "rejected"
    return line


def _params(cases):
    return [c if hasattr(c, "marks") else pytest.param(*c, id=_case_id(c[0])) for c in cases]


@pytest.mark.slow
@pytest.mark.parametrize("args,key", _params(CONFIG_CASES + COMMAND_CASES + KNOWN))
def test_mvsim_rejects_a_bad_input_in_one_line(args, key, inputs, tmp_path):
    _mvsim_rejects(args, key, inputs, tmp_path)


@pytest.mark.parametrize("args,key", _params([
    ("sample_hz=0", "sample_hz"),
    ("gripper.angle=nan", "gripper.angle"),
    ("object.diameter=2", "object.diameter"),
    (f"{CAL}/slope_positive.json", "vbfm.calibration"),
]))
def test_a_few_bad_inputs_quickly(args, key, inputs, tmp_path):
    """A sample of the slow table in the quick suite."""
    _mvsim_rejects(args, key, inputs, tmp_path)


# -- the other commands ---------------------------------------------------------------------------
OTHER_CASES = [
    (report.main, "mvsim-report", "{inputs}/nothing --out {out}", "nothing"),
    (report.main, "mvsim-report", "{inputs}/cal/empty.json --out {out}", "empty.json"),
    (report.main, "mvsim-report", "{inputs}/runs", "--out"),
    (report.main, "mvsim-report", "", "dirs"),
    (check.main, "mvsim-check", "{inputs}/nothing --thresholds {inputs}/thresholds/list.yaml", "nothing"),
    (check.main, "mvsim-check", "{inputs}/runs --thresholds {inputs}/nothing.yaml", "nothing.yaml"),
    (check.main, "mvsim-check", "{inputs}/runs", "--thresholds"),
    *[(check.main, "mvsim-check", f"{{inputs}}/runs --thresholds {{inputs}}/thresholds/{name}", name) for name in THRESHOLD_FILES],
    (playback.main, "mvsim-playback", "{inputs}/nothing --frame 0", "nothing"),
    (playback.main, "mvsim-playback", "{inputs}/runs/empty --frame 0", "images.mcap"),
    (playback.main, "mvsim-playback", "{inputs}/runs/empty --frame -1", "--frame"),
    (playback.main, "mvsim-playback", "{inputs}/runs/empty --frame abc", "--frame"),
    (playback.main, "mvsim-playback", "{inputs}/runs/empty --video {out}/v.mp4 --speed 0", "--speed"),
    (playback.main, "mvsim-playback", "{inputs}/runs/empty --video {out}/v.mp4 --speed nan", "--speed"),
    (playback.main, "mvsim-playback", "{inputs}/runs/empty --video {out}/v.mp4 --speed -2", "--speed"),
    (playback.main, "mvsim-playback", "{inputs}/runs/empty --video {out}/v.avi", "--video"),
    (playback.main, "mvsim-playback", "{inputs}/runs/empty", "--frame"),
    (playback.main, "mvsim-playback", "{inputs}/runs/empty --frame 0 --video {out}/v.mp4", "--video"),
]


@pytest.mark.parametrize("main,prog,args,expected", [pytest.param(*c, id=f"{c[1]}-{_case_id(c[2])}") for c in OTHER_CASES])
def test_other_commands_reject_a_bad_input_in_one_line(main, prog, args, expected, inputs, tmp_path):
    argv = args.format(inputs=inputs, out=tmp_path / "out").split()
    code, _, err = _call(main, argv)
    _assert_one_line(code, err, f"{prog}: error: ", expected)


# -- direct checks of the file loaders --------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(CAL_FILES))
def test_a_bad_calibration_file_is_one_line_naming_the_field(name, inputs):
    with pytest.raises(ValueError) as info:
        vbfm.load(inputs / "cal" / name)
    assert CAL_FIELDS[name] in str(info.value)
    assert len(str(info.value).splitlines()) == 1


def test_a_good_calibration_file_loads(tmp_path):
    path = tmp_path / "calibration.json"
    path.write_text(json.dumps(GOOD_CAL))
    cal = vbfm.load(path)
    assert cal.slope_N_per_m == GOOD_CAL["slope_N_per_m"] and cal.n_points == 24 and cal.source == str(path)


def test_the_calibration_message_names_the_file_and_the_field(inputs, config):
    from mvsim.schema import ConfigError

    path = inputs / "cal" / "slope_positive.json"
    with pytest.raises(ConfigError) as info:
        config(f"vbfm.calibration={path}")
    assert str(info.value) == f"vbfm.calibration: {path}: slope_N_per_m must be < 0: a shorter gap means more force (got 2.7)"


@pytest.mark.parametrize("name", sorted(THRESHOLD_FILES))
def test_a_bad_thresholds_file_is_a_one_line_value_error(name, inputs):
    with pytest.raises(ValueError) as info:
        check.load_thresholds(inputs / "thresholds" / name)
    assert len(str(info.value).splitlines()) == 1


def test_the_paper_thresholds_load():
    assert check.load_thresholds(Path(__file__).parents[1] / "mvsim" / "thresholds" / "paper.yaml")["completed"] == {"equals": True}


@pytest.mark.parametrize("name,line", [("experiment/bad_yaml.yaml", 4), ("experiment/tab.yaml", 3)])
def test_invalid_yaml_is_one_line_with_the_file_and_line(name, line, inputs):
    path = inputs / "conf" / name
    with pytest.raises(yaml.YAMLError) as info, path.open() as f:
        yaml.safe_load(f)
    text = _one_line(info.value)
    assert text.startswith(f"{path}: line {line}: invalid YAML")
    assert len(text.splitlines()) == 1


# -- every key has a rule ---------------------------------------------------------------------------
def leaf_keys(node: DictConfig, prefix: str = "") -> list[str]:
    """Dotted keys of the schema's leaves; a Dict field (controller presets) is one leaf."""
    keys = []
    for key in node.keys():
        child, full = node._get_node(key), f"{prefix}{key}"
        if isinstance(child, DictConfig) and child._metadata.object_type not in (None, dict):
            keys += leaf_keys(child, f"{full}.")
        else:
            keys.append(full)
    return keys


def test_every_config_key_has_a_rejected_value_in_the_table():
    rejected = {key for _, key in CONFIG_CASES}
    keys = leaf_keys(OmegaConf.structured(Config))
    assert len(keys) > 100
    uncovered = [k for k in keys if not any(r == k or r.startswith((f"{k}[", f"{k}.")) for r in rejected)]
    assert not uncovered, f"keys without a bad value in CONFIG_CASES: {uncovered}"


def test_the_table_holds_at_least_150_bad_inputs():
    assert len(CONFIG_CASES) + len(COMMAND_CASES) + len(OTHER_CASES) >= 150


# -- and no rule is too tight ----------------------------------------------------------------------
EXPERIMENTS = sorted(p.stem for p in (Path(__file__).parents[1] / "conf" / "experiment").glob("*.yaml"))


@pytest.mark.parametrize("overrides", [
    [],
    *[[f"experiment={name}"] for name in EXPERIMENTS],
    *[[f"sample_hz={hz}"] for hz in (1, 2, 3, 7, 13, 50, 100, 200)],
    ["task=calibration", "sample_hz=1"],
    ["task=stability", "stability.repeats=10000"],
    ["stop_after=gripper_position", "hold.duration=600", "sample_hz=1000"],
    ["physics.max_step=1e-6"],
    ["camera.noise_std=2", "camera.blur_sigma=1.5"],
    ["vision.filter_size=1", "vision.decimation=1"],
    ["experiment=original_generation", "sample_hz=200"],
    ["actuator=piezo", "controller/force=improved_pid_piezo"],
    ["actuator=piezo", "experiment=force_control", "sample_hz=10"],
], ids=lambda o: " ".join(o) or "defaults")
def test_legitimate_configs_still_validate(config, overrides):
    config(*overrides)
