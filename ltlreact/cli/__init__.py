"""The ``ltlreact`` command line: a thin layer over the library API.

One module per verb, ``<name>_cmd.py``, defining ``HELP``,
``add_arguments(parser)`` and ``run(args) -> int``: it parses the arguments,
calls the library and formats the output (docs/cli.md); :mod:`.main` lists
the verbs, :mod:`.common` holds what they share (the default spec, group
names).

May import every ``ltlreact`` package and ``monitors``; nothing imports it.
"""
