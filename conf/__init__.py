# Makes conf/ importable as mvsim.conf, so Hydra finds it as pkg://mvsim.conf from an
# editable or a plain install, whatever the working directory. mvsim/conf links here so that
# a process started in the source tree (submitit workers, python -m) finds it too.
