"""mvsim: vision-based micromanipulation simulator (Yu and Hao, Actuators 2023, 12(2), 78).

The Python API (:mod:`mvsim.api`): ``mvsim.run(overrides, out)``, ``mvsim.load(run_dir)``,
``mvsim.find(dirs)``, ``mvsim.report(run_dirs, out)`` and the ``mvsim.Run`` they return.
"""

__version__ = "0.1.0"

_API = ("run", "load", "find", "report", "compose", "configure", "generate_images", "gains", "experiments", "Run")
__all__ = list(_API)


def __getattr__(name: str):
    # The API on first use: ``import mvsim`` alone loads neither Hydra nor pymunk.
    if name in _API:
        from mvsim import api

        return getattr(api, name)
    raise AttributeError(f"module 'mvsim' has no attribute {name!r}")
