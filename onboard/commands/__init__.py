"""Sub-commands of the ``onboard`` command line.

Each module in this package defines ``NAME`` (the sub-command), ``HELP`` (one line),
``add_arguments(parser)`` and ``run(args) -> int``. ``onboard.cli`` discovers them, so a
new command is a new module here and nothing else changes.
"""
