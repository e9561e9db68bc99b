# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The Campbell diagram as 2-D geometry, without Rerun: lines, markers, axes, labels.

A Rerun 0.41 time series plots over the time panel's timeline only and
labels a sequence axis ``#0 ... #5000``; drawn as geometry in a 2-D view
the diagram shows on every timeline, with its axes in rpm and Hz.

Data coordinates: x = input speed in rpm, y = -frequency in Hz (Rerun's
2-D view has y down); a transform scales them into the fixed scene of
:data:`BOUNDS` (x 0..WIDTH, y 0..-HEIGHT), so that the view's bounds do
not depend on the revision. The frequency axis ends a little above what the
harmonics reach at the highest speed (no crossing lies higher); the modes
above it are listed in a note above the plot.

A speed-split pair (Lin & Parker's translational modes with the carrier
turning) is two lines; given the whirl sense of each mode at the top speed
(:func:`~planet_gear_ros.core.whirl.whirl_senses`), a line's name says
``forward whirl`` or ``backward whirl`` and its label ``FW`` or ``BW``.
"""

import dataclasses
import math

import numpy as np

from planet_gear_ros.core.units import RPM_PER_RAD_S
from planet_gear_ros.rerun_output.chart import nice_step

WIDTH = 10.0
HEIGHT = 7.0
#: What the view shows (scene units): axes, tick labels, titles, line labels.
BOUNDS = ([-1.2, WIDTH + 2.6], [-HEIGHT - 1.2, 1.3])
#: Frequencies that agree to this (relative) at every speed are one line.
COINCIDENT = 1e-6


@dataclasses.dataclass(frozen=True)
class ModeLine:
    """
    One drawn line: the modes on it (0-based), their classes, the line (rpm, -Hz).

    ``whirl`` is ``'forward'``, ``'backward'`` (at the top speed) or None.
    """

    modes: tuple
    classes: tuple
    points: np.ndarray
    name: str
    whirl: str = None


@dataclasses.dataclass(frozen=True)
class CampbellChart:
    """
    Geometry of one Campbell diagram in data coordinates (rpm, -Hz).

    Attributes
    ----------
    scale : (float, float)
        Scene units per rpm and per Hz.
    top_hz, top_rpm : float
        Ends of the axes.
    lines : list of ModeLine
        One per distinct natural-frequency curve below ``top_hz``.
    harmonics : list of (k, ndarray (2, 2))
        Each harmonic line, cut at the top of the plot.
    above : list of str
        The modes above ``top_hz`` (``mode 14: 5963.8 Hz``).
    axes, grid : list of ndarray
        Axis lines and grid lines.
    ticks : list of (position, text)
        Tick labels and axis titles.
    operating : (float, float) or None
        The operating range in rpm within the axis (None: not given).

    """

    scale: tuple
    top_hz: float
    top_rpm: float
    lines: list
    harmonics: list
    above: list
    axes: list
    grid: list
    ticks: list
    operating: tuple = None


def _groups(frequencies):
    """Group the columns of ``frequencies`` (S, n) whose curves coincide."""
    groups = []
    for j in range(frequencies.shape[1]):
        column = frequencies[:, j]
        for group in groups:
            reference = frequencies[:, group[0]]
            if np.all(np.abs(column - reference) <= COINCIDENT * np.abs(reference) + 1e-9):
                group.append(j)
                break
        else:
            groups.append([j])
    return groups


def _mode_span(modes):
    first, last = modes[0] + 1, modes[-1] + 1
    return f'mode {first:02d}' if first == last else f'modes {first:02d}-{last:02d}'


def _classes_text(classes):
    counts = {c: classes.count(c) for c in dict.fromkeys(classes)}
    return ', '.join(c if n == 1 else f'{n} {c}' for c, n in counts.items())


def line_name(modes, classes, frequencies, speed_dependent, whirl=None):
    """
    Name of a drawn line, e.g. ``modes 05-08: 1779.4 Hz (rotational, 3 planet)``.

    For a speed-dependent spectrum: the frequency at rest and at the highest
    speed, and the whirl sense where it is known (``..., translational,
    backward whirl)``).
    """
    f = frequencies[:, modes[0]]
    at = (f'{f[0]:.1f} Hz at rest, {f[-1]:.1f} Hz at top speed' if speed_dependent
          else f'{f[0]:.1f} Hz')
    sense = f', {whirl} whirl' if whirl else ''
    return f'{_mode_span(modes)}: {at} ({_classes_text(list(classes))}{sense})'


def line_whirl(modes, whirls):
    """Return the whirl sense shared by every mode of a line, else None."""
    senses = {whirls[j] for j in modes} if whirls is not None else {None}
    return senses.pop() if len(senses) == 1 else None


def campbell_chart(campbell, whirls=None, operating_rpm=None):
    """
    Lay out the Campbell diagram of ``campbell``.

    Parameters
    ----------
    campbell : Campbell
        :class:`~planet_gear_ros.core.operation.campbell.Campbell`; rigid
        modes (0 Hz at every speed) are left out.
    whirls : sequence, optional
        Per column of ``campbell.frequencies_hz`` the whirl sense at the top
        speed (``'forward'``, ``'backward'`` or None).
    operating_rpm : (float, float), optional
        Lowest and highest operating speed in rpm (min_operating_speed,
        max_input_speed), cut to the axis (which ends where the data do).

    """
    rpm = np.asarray(campbell.speeds_rpm, dtype=float)
    f = np.asarray(campbell.frequencies_hz, dtype=float)
    top_rpm = float(rpm[-1]) or 1.0
    reach = max(campbell.harmonics) * campbell.mesh_hz_per_rad_s * float(
        campbell.speeds_rad_s[-1])
    live = [j for j in range(f.shape[1]) if np.any(f[:, j] > 0)]
    highest = max(float(np.nanmax(f[:, live], initial=0.0)), 1.0) if live else 1.0
    limit = min(1.05 * reach, 1.02 * highest) if reach > 0 else 1.02 * highest
    step = nice_step(limit, 8)
    top_hz = step * math.ceil(limit / step)
    lines, above = [], []
    for group in _groups(f[:, live]):
        modes = tuple(live[j] for j in group)
        classes = tuple(str(campbell.classes[0, j]) for j in modes)
        curve = f[:, modes[0]]
        whirl = line_whirl(modes, whirls)
        name = line_name(modes, classes, f, campbell.speed_dependent, whirl)
        if np.nanmin(curve) > top_hz:
            above.append(name)
            continue
        lines.append(ModeLine(modes, classes, np.stack([rpm, -curve], axis=1), name, whirl))
    harmonics = []
    for k in campbell.harmonics:
        slope = k * campbell.mesh_hz_per_rad_s / RPM_PER_RAD_S      # Hz per rpm
        end = min(top_rpm, top_hz / slope) if slope > 0 else top_rpm
        harmonics.append((k, np.array([[0.0, 0.0], [end, -slope * end]])))
    rpm_step = nice_step(top_rpm)
    rpm_ticks = np.arange(0.0, top_rpm + rpm_step / 2, rpm_step)
    hz_ticks = np.arange(0.0, top_hz + step / 2, step)
    sx, sy = WIDTH / top_rpm, HEIGHT / top_hz
    grid = ([np.array([[0.0, -t], [top_rpm, -t]]) for t in hz_ticks[1:]]
            + [np.array([[t, 0.0], [t, -top_hz]]) for t in rpm_ticks[1:]])
    axes = [np.array([[0.0, 0.0], [top_rpm, 0.0]]), np.array([[0.0, 0.0], [0.0, -top_hz]])]
    # Offsets in scene units, converted to data units; Rerun draws a label
    # centred below its point.
    ticks = [((t, 0.12 / sy), f'{t:g}') for t in rpm_ticks]
    ticks += [((-0.45 / sx, -t - 0.22 / sy), f'{t:g}') for t in hz_ticks]
    ticks += [((top_rpm / 2, 0.62 / sy), 'input speed / rpm'),
              ((0.0, -top_hz - 0.75 / sy), 'f / Hz')]
    operating = None
    if operating_rpm is not None:
        low, high = (min(max(float(s), 0.0), top_rpm) for s in operating_rpm)
        operating = (low, high)
    return CampbellChart((sx, sy), top_hz, top_rpm, lines, harmonics, above, axes, grid,
                         ticks, operating)
