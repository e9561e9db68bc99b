# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""Copyright headers: ament_copyright where installed, plus a local check."""

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HEADER = '# Copyright 2026 planet_gear_ros maintainers'
SPDX = '# SPDX-License-Identifier: Apache-2.0'
SKIP_DIRS = {'build', 'install', 'log', 'recordings'}


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright(monkeypatch):
    # ament_copyright is not on PyPI; with a system ROS install it is.
    main = pytest.importorskip('ament_copyright.main').main
    monkeypatch.chdir(ROOT)
    rc = main(argv=['.', 'test'])
    assert rc == 0, 'Found errors'


def _source_files():
    for dirpath, dirnames, filenames in os.walk(ROOT):
        dirnames[:] = sorted(
            d for d in dirnames
            if d[0] not in '._' and d not in SKIP_DIRS
            and not d.endswith('.egg-info'))
        for name in sorted(filenames):
            if name.endswith('.py'):
                yield Path(dirpath, name)
    yield ROOT / 'scripts' / 'modal_node'


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright_header_present():
    missing = []
    for path in _source_files():
        text = path.read_text(encoding='utf-8')
        if not text.strip():
            continue  # empty files (e.g. __init__.py) need no header
        head = text.splitlines()[:4]
        if HEADER not in head or SPDX not in head:
            missing.append(str(path.relative_to(ROOT)))
    assert not missing, \
        'Missing "%s" / "%s" in the first lines of:\n' % (HEADER, SPDX) + \
        '\n'.join(missing)
