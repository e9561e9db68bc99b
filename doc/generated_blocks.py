# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Refresh the generated blocks of the documentation from the code.

A block is the output of one command line of the package, between two
HTML comments (invisible on GitHub and in Sphinx)::

    <!-- generated: config --markdown --set model=lin_parker -->
    ...what `python -m planet_gear_ros config --markdown ...` prints...
    <!-- end generated -->

``generated text:`` puts the output in a ```` ```text ```` fence (for
``--help``), ``generated console:`` in a ```` ```console ```` fence below
the command.  ``python doc/generated_blocks.py`` rewrites every block of
README.md, bench/README.md and doc/**/*.md; ``--check`` changes nothing and
exits with status 1, naming the stale blocks, when one differs from what
the code prints now (test/test_docs.py runs it).  The commands run in this
process, from the repository root, at a fixed terminal width of 100.
"""

import argparse
import contextlib
import difflib
import io
import os
from pathlib import Path
import re
import shlex
import sys

ROOT = Path(__file__).resolve().parents[1]
BLOCK = re.compile(r'(?P<open><!-- generated(?: (?P<fence>text|console))?: '
                   r'(?P<args>[^\n]*?) -->\n)(?P<body>.*?)'
                   r'(?P<close><!-- end generated -->)', re.S)
HELP_WIDTH = '100'


def pages():
    """Return the documentation pages that may hold generated blocks."""
    return [ROOT / 'README.md', ROOT / 'bench' / 'README.md',
            *sorted((ROOT / 'doc').rglob('*.md'))]


def command_output(args):
    """
    Return what ``python -m planet_gear_ros ARGS`` prints on stdout.

    Parameters
    ----------
    args : str
        The arguments as they would be typed in a shell.

    Raises
    ------
    RuntimeError
        When the command fails (exit status other than 0).

    """
    from planet_gear_ros import cli
    os.environ['COLUMNS'] = HELP_WIDTH  # argparse wraps --help to the terminal
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        try:
            status = cli.main(shlex.split(args))
        except SystemExit as end:  # --help ends through argparse
            status = end.code
    if status:
        raise RuntimeError(f'python -m planet_gear_ros {args}: exit status {status}')
    return out.getvalue()


def render(match):
    """Return the block of ``match`` with its body as the code prints it now."""
    body = command_output(match['args'])
    if match['fence'] == 'text':
        body = f'```text\n{body}```\n'
    elif match['fence'] == 'console':
        body = f'```console\n$ python -m planet_gear_ros {match["args"]}\n{body}```\n'
    return match['open'] + body + match['close']


def refreshed(text):
    """Return ``text`` with every generated block rendered anew."""
    with contextlib.chdir(ROOT):
        return BLOCK.sub(render, text)


def main(argv=None):
    """Rewrite (or with ``--check`` compare) every generated block; return the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--check', action='store_true',
                        help='change nothing; exit 1 if a block is stale')
    arguments = parser.parse_args(argv)
    stale = []
    for page in pages():
        if not page.is_file():
            continue
        text = page.read_text(encoding='utf-8')
        new = refreshed(text)
        if new == text:
            continue
        name = str(page.relative_to(ROOT))
        stale.append(name)
        if arguments.check:
            sys.stdout.writelines(difflib.unified_diff(
                text.splitlines(keepends=True), new.splitlines(keepends=True), name,
                f'{name} (generated now)'))
        else:
            page.write_text(new, encoding='utf-8')
            print(f'rewrote {name}')
    if arguments.check and stale:
        print(f'stale generated blocks in {", ".join(stale)}: '
              'run python doc/generated_blocks.py')
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
