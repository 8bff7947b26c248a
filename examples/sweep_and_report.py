"""A small sweep through the Python API (one run per reference force), then its report.

    python examples/sweep_and_report.py [OUT_DIR]
"""

import sys
from pathlib import Path

import mvsim

out = Path(sys.argv[1] if len(sys.argv) > 1 else "outputs/examples/sweep")
for k, force in enumerate([40e-6, 65e-6, 80e-6]):
    run = mvsim.run([f"reference_force={force}", "stop_after=force_control", "vbfm.calibration=paper", "record.images=none", "overwrite=true"], out=out / "runs" / str(k))
    f = run.metrics["force_control"]
    print(f"{force * 1e6:4.0f} uN: settling {f['settling_time_s']:.3f} s, max VBFM error {f['max_force_error_uN']:.2f} uN")

summary = mvsim.report([out / "runs"], out / "report")
print(f"report of {summary['runs']} runs: {out / 'report' / 'index.html'}, one row per run in {out / 'report' / 'runs.csv'}")
