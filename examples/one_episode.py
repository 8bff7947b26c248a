"""Run one episode through the Python API, then read it back: metrics, state series, frames.

    python examples/one_episode.py [OUT_DIR]
"""

import sys

import mvsim

out = sys.argv[1] if len(sys.argv) > 1 else "outputs/examples/one_episode"
run = mvsim.run(["stop_after=jaw_position", "record.images=10", "overwrite=true"], out=out)
print(f"{run.path}: {run.status}")
jaw = run.metrics["jaw_position"]
print(f"jaw position: {jaw['adjustment_time_s']:.3f} s, max contact force {jaw['max_contact_force_uN']:.2f} uN")

df = run.to_pandas()  # one column per field, units in the names
closing = df[df["stage"] == "jaw_position"]
print(closing[["t [s]", "measured.g1 [m]", "true.jaw_gap [m]"]].tail(3).to_string(index=False))

t, image = next(run.frames())
print(f"first frame at t = {t:.3f} s, {image.shape[1]} x {image.shape[0]} px")

again = mvsim.load(out)
assert again.metrics == run.metrics
