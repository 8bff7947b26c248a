"""The MCAP files for Foxglove users: a complete state schema with units, the camera calibration topic, the shipped layout."""

import json

import numpy as np
import pytest
from mcap.reader import make_reader

import mvsim
from mvsim.data.foxglove_layout import layout_json, shipped
from mvsim.data.recorder import CALIBRATION_TOPIC, IMAGE_TOPIC, STATE_TOPIC
from mvsim.schema import fields


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    return mvsim.run(["stop_after=hold", "hold.duration=0.3", "record.images=all"], out=tmp_path_factory.mktemp("mcap") / "run")


def _schema(path):
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    return {s.name: s for s in summary.schemas.values()}, {c.topic: c for c in summary.channels.values()}


def _leaves(node, prefix=""):
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _leaves(v, f"{prefix}{k}.")
    else:
        yield prefix[:-1]


def test_every_recorded_field_is_in_the_schema_with_its_unit(run):
    schemas, channels = _schema(run.path / "state.mcap")
    schema = json.loads(schemas["mvsim.State"].data)
    assert channels[STATE_TOPIC].schema_id
    with open(run.path / "state.mcap", "rb") as f:
        names = set()
        for _, _, message in make_reader(f).iter_messages(topics=[STATE_TOPIC]):
            names |= set(_leaves(json.loads(message.data)))
    for name in names:
        node = schema
        for part in name.split("."):
            assert "properties" in node and part in node["properties"], name
            node = node["properties"][part]
        unit = fields.unit(name)
        assert unit, name
        assert node["description"] and (unit in ("-", "bool") or f"[{unit}]" in node["description"]), (name, node)
        assert node["type"] in ("number", "boolean", "string", "array")


def test_the_jaws_have_one_name_everywhere(run):
    df = run.to_pandas(units=False)
    sides = {c.rsplit("_", 1)[-1] for c in df.columns if c.split(".")[-1].startswith(("contact_", "face_", "bonded_", "separation_")) and not c.endswith("_px")}
    sides |= {c.split("_")[-2] for c in df.columns if c.endswith("_px") and "face" in c}
    assert sides <= {"left", "right", "force", "mean", "peak"}, sides
    # The vision's left jaw is the plant's left jaw: both report contact in force control.
    fc = df[df["stage"] == "force_control"]
    assert fc["measured.contact_left"].astype(bool).iloc[-1] and fc["true.contact_left"].astype(bool).iloc[-1]


def test_each_frame_has_its_camera_calibration(run):
    from mcap_protobuf.decoder import DecoderFactory

    schemas, channels = _schema(run.path / "images.mcap")
    assert "foxglove.CameraCalibration" in schemas and CALIBRATION_TOPIC in channels and IMAGE_TOPIC in channels
    df = run.to_pandas(units=False)
    with open(run.path / "images.mcap", "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        cals = [(m.log_time / 1e9, decoded) for _, _, m, decoded in reader.iter_decoded_messages(topics=[CALIBRATION_TOPIC])]
    assert len(cals) == len(df)
    for (t, cal), (_, row) in zip(cals, df.iterrows()):
        assert t == pytest.approx(row["t"])
        fx = row["camera.focal_length"] / run.config.camera.pixel_size
        assert np.allclose([cal.K[0], cal.K[4]], [fx, fx]) and (cal.width, cal.height) == (1000, 1000)
    # The zoom shows: the focal length in pixels grows 3.5 times over camera control.
    assert cals[-1][1].K[0] / cals[0][1].K[0] == pytest.approx(3.5)


def test_the_shipped_foxglove_layout_is_current_and_names_recorded_topics(run):
    text = shipped().read_text()
    assert text.strip() == layout_json().strip()
    layout = json.loads(text)
    topics = {IMAGE_TOPIC, CALIBRATION_TOPIC, STATE_TOPIC}
    used = set()

    def walk(node):
        if isinstance(node, dict):
            for v in node.values():
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)
        elif isinstance(node, str) and node.startswith("/"):
            used.add(node.split(".")[0])
            if node.startswith(STATE_TOPIC + "."):
                assert fields.field(node[len(STATE_TOPIC) + 1 :]) is not None or node.endswith(".stage"), node

    walk(layout)
    assert used == topics


@pytest.mark.parametrize("every", [1, 3])
@pytest.mark.parametrize("overrides", [["camera.noise_std=2"], ["camera=microscope"]], ids=["gaussian", "photon"])
def test_a_noisy_run_is_stored_as_radiance_and_read_back_to_the_same_bytes(overrides, every, config, tmp_path):
    """The frames the loop measured, read back from images.mcap by read_frames (which the API,
    playback and the report read through): equal to the bit, from the radiance and the noise
    draws, every frame or every third, at a fraction of the noisy frames' size."""
    from mvsim.control.episode import Loop
    from mvsim.control.stages import episode_stages
    from mvsim.data.recorder import RADIANCE_TOPIC, Recorder, read_frames
    from mvsim.schema import Stage
    from mvsim.vision import vbfm

    cfg = config(*overrides)
    recorder = Recorder(tmp_path, every)
    loop = Loop(cfg, vbfm.PAPER, recorder)
    seen, render = [], loop.render_frame
    loop.render_frame = lambda: seen.append(render().copy()) or seen[-1]
    assert loop.run(episode_stages(), Stage.gripper_position)[0]
    recorder.close({})
    _, channels = _schema(tmp_path / "images.mcap")
    assert RADIANCE_TOPIC in channels
    back = [frame for _, _, frame in read_frames(tmp_path / "images.mcap")]
    seen_kept = seen[::every]
    assert len(back) == len(seen_kept) > 3
    assert all(np.array_equal(a, b) for a, b in zip(seen_kept, back))
    # Noise: no two frames alike, and a noisy mono8 frame (~1 MB) is not what is stored.
    assert not np.array_equal(seen[0], seen[1])
    assert (tmp_path / "images.mcap").stat().st_size < 0.15 * len(seen_kept) * seen[0].nbytes
