"""File formats and nothing numerical: atomic writes, TOML with key lines, model files, case
files, the results file and time-series CSV."""
