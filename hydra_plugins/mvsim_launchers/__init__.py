"""mvsim's submitit launchers where Hydra instantiates launchers from: the hydra_plugins namespace package.

The code is mvsim.runner.launchers; these subclasses only give the classes names under hydra_plugins.
"""
from mvsim.runner import launchers


class LocalLauncher(launchers.LocalLauncher):
    pass


class SlurmLauncher(launchers.SlurmLauncher):
    pass
