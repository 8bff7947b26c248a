"""This checkout against an earlier commit, A/B interleaved on the same machine at the same time.

    python benchmarks/against.py --commit REF [--rounds 2] [--json FILE]

On a shared machine two measurements minutes apart differ by a third, so a speed-up is measured
against the commit before it, taking turns: each round runs, for the earlier commit (a git
worktree of REF, put first on PYTHONPATH, with REF's console scripts: :func:`commit_bin`) and
then for this checkout, in fresh processes,

- the default, the microscope and the turned (``gripper.angle=0.1``) episode: the loop's process
  CPU time per simulated second (the best of two episodes a process, images recorded, the
  calibration excluded), as a real-time factor;
- one default ``mvsim`` process, cache warm: its CPU time beyond the episode (``benchmarks/process.py``);
- ``mvsim-reproduce --only`` the paper's own experiments into an empty folder with an empty
  cache: their wall time and the CPU time of the whole reproduction.

``--json`` writes every round's numbers; ``python -m mvsim.reporting.readme`` puts their medians
into the README.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
EPISODES = {"default": [], "microscope": ["camera=microscope"], "turned": ["gripper.angle=0.1"]}
EPISODE = r"""
import json, sys, tempfile, time
from pathlib import Path
from hydra import compose, initialize_config_module
from mvsim.control.episode import Loop
from mvsim.control.stages import episode_stages
from mvsim.data.recorder import Recorder, image_policy
from mvsim.runner.configure import build_config
from mvsim.vision import vbfm
with initialize_config_module(config_module="mvsim.conf", version_base="1.3"):
    cfg = build_config(compose(config_name="config", overrides=sys.argv[1:]))
factors = []
for _ in range(2):
    with tempfile.TemporaryDirectory() as tmp:
        recorder = Recorder(Path(tmp), image_policy(cfg.record.images))
        loop = Loop(cfg, vbfm.PAPER, recorder)
        t0 = time.process_time()
        loop.run(episode_stages(), cfg.stop_after)
        cpu = time.process_time() - t0
        recorder.close({})
    factors.append(loop.plant.time / cpu)
print(json.dumps(max(factors)))
"""


def _env(tree: Path | None) -> dict[str, str]:
    env = dict(os.environ)
    if tree is not None:
        env["PYTHONPATH"] = os.pathsep.join([str(tree), *filter(None, [env.get("PYTHONPATH")])])
    return env


def commit_bin(sha: str, where: Path) -> Path:
    """A ``bin`` folder with this environment's Python and the console scripts as commit ``sha``'s
    pyproject.toml names them: a command run from it (``mvsim-reproduce``, and the ``mvsim`` it starts
    next to its own Python) enters the earlier code where that code's entry points are, even if
    they have moved since. The folder is a virtual environment over this one's site-packages."""
    import tomllib

    scripts = tomllib.loads(subprocess.run(["git", "-C", str(REPO), "show", f"{sha}:pyproject.toml"], capture_output=True, text=True, check=True).stdout)["project"]["scripts"]
    venv = Path(sys.prefix)
    (where / "bin").mkdir(parents=True)
    (where / "pyvenv.cfg").write_text((venv / "pyvenv.cfg").read_text())
    (where / "lib").symlink_to(venv / "lib")
    python = where / "bin" / "python"
    python.symlink_to(Path(sys.executable))
    for name, target in scripts.items():
        module, func = target.split(":")
        script = where / "bin" / name
        script.write_text(f"#!{python}\nimport sys\nfrom {module} import {func}\nsys.exit({func}())\n")
        script.chmod(0o755)
    return where / "bin"


def episode_factor(tree: Path | None, overrides: list[str], bin_dir: Path | None = None) -> float:
    python = sys.executable if bin_dir is None else str(bin_dir / "python")
    out = subprocess.run([python, "-c", EPISODE, *overrides], env=_env(tree), capture_output=True, text=True, check=True, cwd=tempfile.gettempdir())
    return float(out.stdout.strip().splitlines()[-1])


def process_beyond(tree: Path | None, bin_dir: Path | None = None) -> float:
    """One default ``mvsim`` process's CPU time beyond its episode, s, with the cache warm
    (``benchmarks/process.py``'s child: a first process fills the cache, the second is timed)."""
    if str(REPO / "benchmarks") not in sys.path:
        sys.path.insert(0, str(REPO / "benchmarks"))
    import process

    python = sys.executable if bin_dir is None else str(bin_dir / "python")
    with tempfile.TemporaryDirectory() as tmp:
        cache_dir = Path(tmp) / "cache"
        for out in ("fill", "timed"):
            r = process.one([], cache_dir, Path(tmp) / out, python=python, env=_env(tree))
    return r["beyond_episode"]


def paper(tree: Path | None, bin_dir: Path | None = None) -> dict[str, float]:
    from mvsim.reporting.reproduce import EXPERIMENTS, STUDIES

    with tempfile.TemporaryDirectory() as tmp:
        env = _env(tree)
        env["MVSIM_CACHE_DIR"] = str(Path(tmp) / "cache")
        reproduce = (Path(sys.executable).parent if bin_dir is None else bin_dir) / "mvsim-reproduce"
        cmd = [str(reproduce), "--only", *[e for e in EXPERIMENTS if e not in STUDIES], "--out", str(Path(tmp) / "out"), "--jobs", "2"]
        done = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=tmp)
        if done.returncode != 0:
            raise RuntimeError(f"mvsim-reproduce exited {done.returncode}: {done.stdout[-2000:]}")
        r = json.loads((Path(tmp) / "out" / "reproduce.json").read_text())
    return {"paper_wall_s": r["paper_wall_s"], "cpu_s": r["cpu_s"]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--commit", required=True, help="the earlier commit (any git revision)")
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    sha = subprocess.run(["git", "-C", str(REPO), "rev-parse", args.commit], capture_output=True, text=True, check=True).stdout.strip()
    head = subprocess.run(["git", "-C", str(REPO), "rev-parse", "HEAD"], capture_output=True, text=True, check=True).stdout.strip()
    rounds = []
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "earlier"
        subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", str(tree), sha], capture_output=True, check=True)
        earlier_bin = commit_bin(sha, Path(tmp) / "earlier-env")
        try:
            for k in range(args.rounds):
                result: dict = {}
                for name, overrides in EPISODES.items():
                    result[name] = {"earlier": episode_factor(tree, overrides, earlier_bin), "this": episode_factor(None, overrides)}
                result["process"] = {"earlier": process_beyond(tree, earlier_bin), "this": process_beyond(None)}
                result["paper"] = {"earlier": paper(tree, earlier_bin), "this": paper(None)}
                rounds.append(result)
                print(f"round {k + 1}: " + "; ".join(f"{n} {result[n]['earlier']:.1f}x -> {result[n]['this']:.1f}x" for n in EPISODES)
                      + f"; process {result['process']['earlier']:.2f} -> {result['process']['this']:.2f} s"
                      + f"; paper {result['paper']['earlier']['paper_wall_s']:.0f} -> {result['paper']['this']['paper_wall_s']:.0f} s", flush=True)
        finally:
            subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(tree)], capture_output=True)
    med = {n: {side: statistics.median(r[n][side] for r in rounds) for side in ("earlier", "this")} for n in (*EPISODES, "process")}
    med["paper"] = {side: {key: statistics.median(r["paper"][side][key] for r in rounds) for key in ("paper_wall_s", "cpu_s")} for side in ("earlier", "this")}
    out = {"earlier": sha, "this": head, "rounds": args.rounds, "median": med, "runs": rounds}
    if args.json is not None:
        args.json.write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
