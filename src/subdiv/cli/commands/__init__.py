"""Sub-commands of the CLI, one module each (discovered by :func:`subdiv.cli.build_parser`)."""
