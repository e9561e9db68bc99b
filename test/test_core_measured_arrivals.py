# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Measured vibration stamped at its arrival: delays of single chunks in a run-up.

A line of order o is cos(2π o θ(t)) over a linear run-up (speed samples on
the ramp: the stream's angle is exact). The Hann window in angle then
leaves every other tracked line at rounding, so any leakage into them is
an error of the angle the stream tracks in. The node sees such delays on a
loaded machine: the executor stamps a chunk late when it was busy.
"""

import math

import numpy as np
import pytest

from planet_gear_ros.core.measured.settings import stream_settings, tracked_lines
from planet_gear_ros.core.measured.stream import VibrationError, VibrationStream
from planet_gear_ros.core.parameters import Parameters

FS, N = 6400.0, 640                   # Hz, samples per chunk (0.1 s)
START, RATE = 100.0, 1.0              # rad/s, rad/s²: Ω = START + RATE t
SPEED_PERIOD_S = 0.005
#: Lin & Parker, ring held: line l3+1 (order 292 per carrier turn), blocks of 2 turns.
PARAMETERS = Parameters(model='lin_parker', vibration_turns_per_block=2)


def angle(lines, t):
    """Return θ(t) in reference turns of the run-up."""
    return lines.reference_per_input * (START * t + 0.5 * RATE * t * t) / (2 * math.pi)


def play(delays, chunks=60):
    """
    Feed the line l3+1 in chunks, chunk c stamped ``delays.get(c, 0)`` s late.

    Returns the lines, the target's index, the blocks and the stream.
    """
    lines = tracked_lines(PARAMETERS)
    target = lines.labels.index('l3+1')
    blocks = []
    stream = VibrationStream(lines, PARAMETERS.max_input_speed, stream_settings(PARAMETERS),
                             on_block=blocks.append)
    k = 0
    for c in range(chunks):
        t = (c * N + np.arange(N)) / FS
        while k * SPEED_PERIOD_S <= t[-1]:
            stream.add_speed(k * SPEED_PERIOD_S, START + RATE * k * SPEED_PERIOD_S)
            k += 1
        x = np.cos(2 * math.pi * lines.orders[target] * angle(lines, t))
        try:
            stream.add_chunk(x, FS, t[-1] + delays.get(c, 0.0))
        except VibrationError as error:
            assert error.kind == 'late'
    stream.add_speed(k * SPEED_PERIOD_S, START + RATE * k * SPEED_PERIOD_S)
    stream.flush()
    return lines, target, blocks, stream


def leakage(blocks, target):
    """Return per block |X_target| - 1 and the largest other line."""
    amplitude = np.array([b.amplitude[:, 0] for b in blocks])
    return amplitude[:, target] - 1.0, np.delete(amplitude, target, axis=1).max(axis=1)


def test_a_late_first_chunk_does_not_detune_the_orders():
    """The sample clock starts at the first arrival, 30 ms late: the angle is read at the lead."""
    delay = 0.03
    lines, target, blocks, stream = play({0: delay})
    assert stream.counts['gap'] == stream.counts['late'] == 0
    # On the first arrival's clock the angle would turn o ρ δ dΩ/dt too fast: 0.17 of a
    # frequency bin of the 2-turn block, about 3 % of the line in its neighbours.
    after = [b for b in blocks if b.start_s > (N - 1) / FS + delay]
    assert len(after) >= 5
    error, others = leakage(after, target)
    assert np.abs(error).max() < 1e-6 and others.max() < 1e-6, (error, others)
    # Their speed is the ramp's at the true mean time, δ before the clock's.
    speeds = np.array([b.speed - (START + RATE * (b.time_s - delay)) for b in after])
    assert np.abs(speeds).max() < 1e-9


def test_the_angle_does_not_jump_where_the_lead_changes():
    """A chunk 20 ms late within the jitter moves the mean lead by 1 ms: the angle goes on."""
    lines, target, blocks, stream = play({20: 0.02})
    assert stream.counts['gap'] == stream.counts['late'] == 0
    # Read at the new lead without going on from the last sample, the line's phase
    # would jump by 2π f x 1 ms at f = 1.03 kHz inside the blocks over it: 8 % of the
    # line in its neighbours. What is left is the mean lead's own error (20 ms / n
    # over the true 0): the angle turns Ω' 1 ms / Ω slow, 0.1 % leaks.
    error, others = leakage(blocks, target)
    assert np.abs(error).max() < 1e-3 and others.max() < 3e-3, (error, others)


@pytest.mark.parametrize('delay', [0.06, 0.09])
def test_the_chunk_after_a_late_one_opens_a_gap(delay):
    """
    Chunk 20 stamped beyond the jitter opens a gap; chunk 21, on time, is refused as late.

    Chunk 22 seems to continue chunk 20 on the sample clock, but the refused
    samples of chunk 21 lie between them: it opens a gap, and no block holds
    chunk 20's samples against chunk 22's.
    """
    lines, target, blocks, stream = play({20: delay})
    assert stream.counts['late'] == 1 and stream.counts['gap'] == 2
    refused_from, refused_to = 21 * N / FS, 22 * N / FS
    for block in blocks:
        assert block.end_s < refused_from or block.start_s >= refused_to
    assert sum(b.start_s >= refused_to for b in blocks) >= 5
    error, others = leakage(blocks, target)
    assert np.abs(error).max() < 1e-6 and others.max() < 1e-6, (error, others)
