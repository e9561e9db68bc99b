# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Every ``$ python -m planet_gear_ros ...`` block of the README prints what it shows.

A block is a fenced ``sh`` block whose first line starts with ``$ ``
(continued by trailing backslashes); the rest of the block is the output,
compared line by line with the command's stdout, run in a scratch directory
(files it writes stay there).
"""

from pathlib import Path
import re
import shlex
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]
BLOCK = re.compile(r'```sh\n(\$ python -m planet_gear_ros .*?)```', re.DOTALL)


def _blocks():
    blocks = []
    for match in BLOCK.finditer((ROOT / 'README.md').read_text(encoding='utf-8')):
        lines = match.group(1).splitlines()
        command = lines.pop(0)[2:]
        while command.endswith('\\'):
            command = command[:-1] + ' ' + lines.pop(0).strip()
        blocks.append((command, lines))
    return blocks


def test_the_readme_shows_command_outputs():
    commands = [command.split()[3] for command, _ in _blocks()]
    # The campbell table (and its 1779 Hz group), the status at a speed, the fit of Table 1.
    assert commands.count('campbell') == 2 and 'fit' in commands


@pytest.mark.parametrize('command, shown', _blocks(), ids=lambda v: v if isinstance(v, str)
                         else None)
def test_readme_output_is_what_the_command_prints(command, shown, tmp_path):
    args = shlex.split(command)
    assert args[:3] == ['python', '-m', 'planet_gear_ros']
    result = subprocess.run([sys.executable, *args[1:]], capture_output=True, text=True,
                            cwd=tmp_path, timeout=300)
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == shown


def _normalised(text):
    return ' '.join(text.replace('`', '').split())


def test_readme_quotes_the_unstable_range_as_the_cli_prints_it():
    command = ('python -m planet_gear_ros campbell --params config/lin_parker_1999.yaml '
               '--set max_input_speed=50000')
    readme = (ROOT / 'README.md').read_text(encoding='utf-8')
    assert command in readme
    result = subprocess.run([sys.executable, *shlex.split(command)[1:]], capture_output=True,
                            text=True, cwd=ROOT, timeout=300)
    assert result.returncode == 2
    text = _normalised(readme)
    assert _normalised(result.stdout.splitlines()[-1]) in text
    error = [line for line in result.stderr.splitlines() if line.startswith('error:')][0]
    # Quoted up to the count of growing eigenvalues, then '(...)'.
    assert _normalised(error[:error.index(' (2 growing')]) in text
    critical = len(result.stdout.splitlines()) - 3   # header, table head, the UNSTABLE line
    assert f'prints the {critical} critical speeds below it' in text


def test_readme_echo_of_latched_topics_gets_them_on_jazzy():
    """Any QoS flag starts from the best-effort sensor profile, which gets no latched message."""
    readme = (ROOT / 'README.md').read_text(encoding='utf-8')
    echoes = [line for line in readme.splitlines() if line.startswith('ros2 topic echo')]
    latched = [line for line in echoes if '--qos-durability transient_local' in line]
    assert len(latched) >= 4
    for line in latched:
        assert '--qos-reliability reliable' in line, line
    for topic in ('/fit_result', '/frequency_sensitivities', '/critical_speeds'):
        assert any(topic in line and '--full-length' in line for line in latched), topic
