# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Benchmark 7: the soak test at its full count, 5 000 parameter changes.

Runs ``test/test_node_robustness.py``'s soak test (``make test`` runs it
with a reduced count) with PLANET_GEAR_SOAK_CHANGES=5000: resident memory
growth ≤ 10 MB, no leaked threads or file handles, every accepted change
published exactly once.
"""

import os
from pathlib import Path
import subprocess
import sys
import time

HERE = Path(__file__).resolve().parent
CHANGES = 5000


def main(results_dir, quick=False):
    """Run the soak test; return its outcome and a printable table."""
    changes = 1000 if quick else CHANGES
    env = dict(os.environ, PLANET_GEAR_SOAK_CHANGES=str(changes))
    start = time.perf_counter()
    done = subprocess.run(
        [sys.executable, '-m', 'pytest', '-q', '-p', 'no:cacheprovider',
         str(HERE.parent / 'test' / 'test_node_robustness.py'), '-k', 'soak'],
        capture_output=True, text=True, env=env, cwd=HERE.parent, timeout=3600)
    wall = time.perf_counter() - start
    passed = done.returncode == 0
    last = done.stdout.strip().splitlines()[-1] if done.stdout.strip() else ''
    result = {'changes': changes, 'passed': passed, 'wall_s': wall, 'pytest': last}
    result['table'] = (f'soak: {changes} parameter changes through the node: '
                       f'{"passed" if passed else "FAILED"} in {wall:.1f} s ({last})')
    if not passed:
        result['output'] = done.stdout[-4000:]
    return result
