# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Benchmark 5: node start to first published spectrum, cold process.

Each run starts a fresh node process through the installed launcher and
reads the ROS log timestamp of its first ``revision 0: spectrum`` line,
which the node writes right after publishing; the figure is that time
minus the moment the process was started. Discovery by a subscriber is not
included (it is benchmark 3's separate figure). Also reported: the import
time of the node module, and that importing it does not import rerun.
"""

import os
from pathlib import Path
import random
import re
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np

STAMP = re.compile(r'\[(\d+\.\d+)\] \[modal_node\]: revision 0: spectrum')


def _first_publication_s(scratch):
    from planet_gear_ros_testing.ros_harness import NodeProcess
    started = time.time()
    process = NodeProcess(scratch)
    try:
        process.wait_for_output('revision 0: spectrum', timeout_s=60.0)
        stamp = float(STAMP.search(process.output()).group(1))
    finally:
        process.stop(signal.SIGINT)
    return stamp - started


def main(results_dir, quick=False):
    """Run the benchmark; return its figures and a printable table."""
    os.environ.setdefault('ROS_DOMAIN_ID', str(random.randint(102, 200)))
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    runs = 3 if quick else 9
    with tempfile.TemporaryDirectory() as scratch:
        starts = [_first_publication_s(Path(scratch)) for _ in range(runs)]
    probe = subprocess.run(
        [sys.executable, '-c',
         'import sys, time; t = time.perf_counter(); import planet_gear_ros.ros.modal_node; '
         'print(time.perf_counter() - t, "rerun" in sys.modules)'],
        capture_output=True, text=True, check=True)
    import_s, rerun_imported = probe.stdout.split()
    seconds = np.asarray(starts)
    result = {
        'runs': runs, 'start_to_first_spectrum_s': {
            'median': float(np.median(seconds)), 'min': float(seconds.min()),
            'max': float(seconds.max())},
        'import_node_module_s': float(import_s),
        'rerun_imported_by_node_module': rerun_imported == 'True',
    }
    result['table'] = '\n'.join([
        f'process start -> first spectrum published, {runs} cold starts',
        f'  median {np.median(seconds) * 1e3:7.0f} ms  (min {seconds.min() * 1e3:.0f}, '
        f'max {seconds.max() * 1e3:.0f})',
        f'  import planet_gear_ros.ros.modal_node: {float(import_s) * 1e3:.0f} ms, '
        f'imports rerun: {rerun_imported}',
    ])
    return result
