"""mvsim's submitit launchers and its designed sweeper where Hydra instantiates plugins from: the hydra_plugins namespace package.

The code is mvsim.runner.launchers and mvsim.runner.design; these subclasses only give the classes names under hydra_plugins.
"""
from mvsim.runner import design, launchers


class LocalLauncher(launchers.LocalLauncher):
    pass


class SlurmLauncher(launchers.SlurmLauncher):
    pass


class DesignSweeper(design.DesignSweeper):
    pass
