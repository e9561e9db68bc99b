# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The launch file, read statically (``launch``/``launch_ros`` are not installed here).

Its ``DeclareLaunchArgument`` calls are read with :mod:`ast`: the
``--show-args`` list of doc/how-to/run_the_node.md is rendered from them, the
arguments that set node parameters name parameters of every formulation's schema. A node renamed as
``node_name`` renames it (``-r __node:=``) is tested in test_node_requests.py.
"""

import ast
from pathlib import Path

import pytest

from planet_gear_ros.core.parameters import specs_of
from planet_gear_ros.core.formulations import FORMULATIONS  # noqa: I100

ROOT = Path(__file__).resolve().parents[1]
LAUNCH = ROOT / 'launch' / 'modal_node.launch.py'
WANTED = {'params_file', 'namespace', 'node_name', 'log_level', 'recording_dir',
          'recording_path', 'rerun_url'}


def _tree():
    return ast.parse(LAUNCH.read_text(encoding='utf-8'))


def declared_arguments():
    """Return ``[(name, description, default or None for a substitution)]`` in order."""
    found = []
    for call in ast.walk(_tree()):
        if isinstance(call, ast.Call) and getattr(call.func, 'id', '') == 'DeclareLaunchArgument':
            keywords = {k.arg: k.value for k in call.keywords}
            default = keywords.get('default_value')
            found.append((call.args[0].value, ast.literal_eval(keywords['description']),
                          default.value if isinstance(default, ast.Constant) else None))
    # ast.walk is breadth first: the list's calls come in their order.
    return found


def node_parameters():
    """Return the launch file's NODE_PARAMETERS mapping."""
    for node in _tree().body:
        if isinstance(node, ast.Assign) and node.targets[0].id == 'NODE_PARAMETERS':
            return ast.literal_eval(node.value)
    raise AssertionError('no NODE_PARAMETERS in the launch file')


def show_args():
    """Render the arguments as ``ros2 launch ... --show-args`` lists them."""
    lines = ["Arguments (pass arguments as '<name>:=<value>'):", '']
    for name, description, default in declared_arguments():
        shown = (f"'{default}'" if default is not None
                 else '<share of planet_gear_ros>/config/gearbox.yaml')
        lines += [f"    '{name}':", f'        {description}', f'        (default: {shown})', '']
    return '\n'.join(lines[:-1])


def test_the_launch_file_declares_what_ros2_launch_users_expect():
    names = [name for name, _, _ in declared_arguments()]
    assert set(names) == WANTED and len(names) == len(WANTED)


def test_the_docs_list_the_arguments_as_show_args_prints_them():
    page = (ROOT / 'doc' / 'how-to' / 'run_the_node.md').read_text(encoding='utf-8')
    block = page.split('<!-- launch-arguments -->\n```text\n')[1].split('\n```')[0]
    assert block == show_args()


@pytest.mark.parametrize('model', sorted(FORMULATIONS))
def test_arguments_that_set_parameters_name_parameters_of_every_model(model):
    mapping = node_parameters()
    assert set(mapping) <= {name for name, _, _ in declared_arguments()}
    assert set(mapping.values()) <= set(specs_of(model))
