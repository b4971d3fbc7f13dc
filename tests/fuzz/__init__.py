"""The tree fuzzer: mutated tree files that validation must answer with located errors (or accept),
never with a traceback, a hang or a memory blow-up. `python -m tests.fuzz --help` runs it at length;
tests/fuzz/test_fuzz.py runs a fast seeded subset and the regression corpus in the default test run."""
