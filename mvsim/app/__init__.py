"""``mvsim-app``: the paper's Image Generation Simulator and main app (Sec. 4, Fig. 14-21) in the browser.

    mvsim-app [--port 8080] [--host 127.0.0.1] [--out outputs] [--reports reports/app] [--configs configs]

Off loopback (``--host 0.0.0.0``) it asks for the token it prints at start
(:mod:`mvsim.app.access`).

Pages: ``/`` the main app (parameters, controllers, simulation with a lamp
per stage and the debug switches, playback, calibration, results),
``/preview`` the Image Generation Simulator, ``/sweeps`` the experiments.
Built on NiceGUI; every number comes from the Python API (:mod:`mvsim.api`),
and runs are ordinary run directories below ``--out`` (``app/DATE/TIME-UID``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def build(out: Path, reports: Path, configs: Path, host: str = "127.0.0.1", port: int = 8080, token: str | None = None) -> None:
    """Register the pages (each browser tab gets its own page objects and runs) and the access rules."""
    import matplotlib

    matplotlib.use("Agg")  # figures are drawn into PNGs, in worker threads
    from nicegui import app, core, ui

    from mvsim.app import access, main_page, preview_page, sweeps_page, worker

    access.install(app, core.sio, host, port, token)

    app.on_shutdown(lambda: worker.shutdown())  # NiceGUI hands a handler with a parameter its App
    reports.mkdir(parents=True, exist_ok=True)
    app.add_static_files("/reports", str(reports))

    @ui.page("/", title="mvsim")
    def _main() -> None:
        main_page.page(out, configs)

    @ui.page("/preview", title="mvsim: Image Generation Simulator")
    def _preview() -> None:
        preview_page.page(configs)

    @ui.page("/sweeps", title="mvsim: sweeps")
    def _sweeps() -> None:
        sweeps_page.page(out, reports)


def run_app() -> None:
    """Entry point of the ``mvsim-app`` command."""
    sys.exit(main(sys.argv[1:]))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="mvsim-app", description="The paper's Image Generation Simulator and main app (Sec. 4, Fig. 14-21) in the browser.")
    parser.add_argument("--port", type=int, default=8080, help="port to serve on (default 8080)")
    parser.add_argument("--host", default="127.0.0.1", help="address to serve on (default 127.0.0.1: this machine only)")
    parser.add_argument("--out", type=Path, default=Path("outputs"), help="where runs and sweeps started in the app go (default outputs)")
    parser.add_argument("--reports", type=Path, default=Path("reports/app"), help="where sweep reports go (default reports/app)")
    parser.add_argument("--configs", type=Path, default=Path("configs"), help="where saved configs go (default configs)")
    args = parser.parse_args(argv)
    try:
        from nicegui import ui
    except ImportError:
        print("mvsim-app: error: the app needs its extra: pip install 'mvsim[app]'", file=sys.stderr)
        return 2
    from mvsim.app import access

    token = None if access.is_loopback(args.host) else access.new_token()
    build(args.out.resolve(), args.reports.resolve(), args.configs.resolve(), args.host, args.port, token)
    if token is None:
        print(f"mvsim-app: serving on http://{args.host}:{args.port}/  (this machine only; Ctrl-C stops it)", flush=True)
    else:
        print(f"mvsim-app: serving on http://{args.host}:{args.port}/?token={token}  (off loopback: the token is needed; Ctrl-C stops it)", flush=True)
    try:
        ui.run(host=args.host, port=args.port, reload=False, show=False, title="mvsim", show_welcome_message=False, reconnect_timeout=10.0)
    except KeyboardInterrupt:
        pass  # Ctrl-C: the shutdown handlers have stopped every job; one line, no traceback
    print("mvsim-app: stopped", flush=True)
    return 0
