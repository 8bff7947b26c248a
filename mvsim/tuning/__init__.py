"""Controller tuning as a study: ``mvsim-tune`` (Optuna, a SQLite study, every trial an ordinary run directory)."""
