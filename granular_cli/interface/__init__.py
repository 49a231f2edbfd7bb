"""What a user writes and calls: the spec (spec.py, sections.py), the names the CLI and the
tables share (names.py), the errors with their exit codes (errors.py), the Python API (api.py)
and the click commands (cli.py: parse, validate, call the API).  Light: no numba."""
