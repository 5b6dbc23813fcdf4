"""The one way the ``armctl`` subcommands declare their options: a table of rows, each the
flag, its help (which gives the real default once) and the other keywords of
:meth:`argparse.ArgumentParser.add_argument`. ``armctl simulate`` and ``armctl sweep`` both
write their plain options as such a table and hand it to :func:`add_options`."""

from __future__ import annotations

import argparse
from collections.abc import Iterable, Mapping

#: One option: its flag, its help text and the remaining ``add_argument`` keywords.
Option = tuple[str, str, Mapping]


def add_options(parser: argparse.ArgumentParser | argparse._ArgumentGroup,
                options: Iterable[Option]) -> None:
    """Adds every option of ``options`` to ``parser`` (or an argument group), in order."""
    for flag, text, keywords in options:
        parser.add_argument(flag, help=text, **keywords)
