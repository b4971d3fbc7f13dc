"""py_trees behaviours behind the tree language: leaves, run-clock decorators, monitors, the strategy
selector and the FSM. Each node knows its tree path and reports events (see `executive.events`)."""
