"""The CLI's subcommands, one module each: ``add_parser(subparsers)`` and ``run(args)``."""
