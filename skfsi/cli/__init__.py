"""The command line, ``skfsi COMMAND ...``: :func:`main` runs it, :func:`build_parser` makes
its parser (the documentation's reference is drawn from it)."""

from skfsi.cli.app import build_parser, main

__all__ = ["build_parser", "main"]
