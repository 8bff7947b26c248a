# Hydra's default job logging, with a log file that goes quiet on a failing disk
# (mvsim.runner.logs.FileHandler) instead of printing a "Logging error" per record. The console shows
# the messages as they are; the run directory's cli.log has them with their time and level.
version: 1
formatters:
  plain:
    format: '%(message)s'
  simple:
    format: '[%(asctime)s][%(name)s][%(levelname)s] - %(message)s'
handlers:
  console:
    class: logging.StreamHandler
    formatter: plain
    stream: ext://sys.stdout
  file:
    class: mvsim.runner.logs.FileHandler
    formatter: simple
    filename: ${hydra.runtime.output_dir}/${hydra.job.name}.log
root:
  level: INFO
  handlers: [console, file]
disable_existing_loggers: false
