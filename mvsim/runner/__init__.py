"""Running: validation, the command line, tasks, sweeps, launchers, composition, the regression gate."""
