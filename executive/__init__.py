"""The executive: the YAML hybrid-tree language (loader, validation, node types), the py_trees
behaviours behind it (strategy selector, condition monitors, FSM, run-clock decorators), the runner
with its trace and report, the `hybridtree` command line, and the tick-by-tick test harness
(`executive.testing`)."""

__version__ = "0.1.0"
"""The release (pyproject.toml reads it from here)."""
