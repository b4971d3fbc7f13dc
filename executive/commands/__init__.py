"""CLI commands, one module each exposing `add_parser(subparsers)` and `run(args) -> int`.
Add a module's dotted name here to make its command available."""

COMMAND_MODULES: tuple[str, ...] = (
    "executive.commands.validate",
    "executive.commands.show",
    "executive.commands.nodes",
    "executive.commands.run",
    "executive.commands.replay",
    "executive.commands.bench",
    "executive.commands.calibrate",
    "executive.commands.detect",
    "executive.commands.compare",
    "executive.commands.train",
    "executive.commands.segment",
    "executive.commands.teleop",
)
