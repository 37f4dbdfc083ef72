"""Subcommands of the ``legjump`` command line; each module exposes ``register(subparsers)``."""
