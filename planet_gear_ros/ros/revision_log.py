# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
What ``modal_node`` logs per revision: one INFO line, warnings once per cause.

The spectrum and critical-speed tables go to DEBUG (``--ros-args
--log-level modal_node:=debug``); ``python -m planet_gear_ros spectrum`` and
``campbell`` print them on request.
"""

from planet_gear_ros.core.operation.diagnostics import LEVEL_NAMES

#: Frequencies named in the line, lowest first.
LISTED_FREQUENCIES = 4


def revision_line(revision, previous, margin):
    """
    Return the INFO line of a complete ``revision``.

    ``previous`` is the parameter set of the revision published before (None
    at startup), ``margin`` the :class:`~planet_gear_ros.core.operation.resonance.Margin`
    at the last speed sample under this revision (None without one).
    """
    p = revision.parameters
    published = revision.at_speed or revision.spectrum
    frequencies = published.frequencies_hz
    listed = ', '.join(f'{f:.4g}' for f in frequencies[:LISTED_FREQUENCIES])
    more = f' … {frequencies[-1]:.5g}' if len(frequencies) > LISTED_FREQUENCIES else ''
    return (f'revision {revision.number}: spectrum of the {p.planet_count}-planet gearbox '
            f'({changes(p, previous)}): {listed}{more} Hz ({len(frequencies)} modes); '
            f'{critical_summary(revision.operation)}; {margin_summary(margin)}')


def superseded_line(revision, previous, newer):
    """Return the INFO line of a revision replaced by ``newer`` before its analysis."""
    p = revision.parameters
    frequencies = (revision.at_speed or revision.spectrum).frequencies_hz
    listed = ', '.join(f'{f:.4g}' for f in frequencies[:LISTED_FREQUENCIES])
    return (f'revision {revision.number}: spectrum of the {p.planet_count}-planet gearbox '
            f'({changes(p, previous)}): {listed} … Hz; superseded by revision {newer} '
            'before its operation analysis (frequencies and modes published only)')


def changes(parameters, previous):
    """Say which parameters differ from ``previous`` (None: the startup set)."""
    if previous is None:
        return 'startup'
    names = parameters.differences(previous)
    if not names:
        return 'no value changed'
    shown = ', '.join(names[:4]) + (f' and {len(names) - 4} more' if len(names) > 4 else '')
    return f'changed {shown}'


def critical_summary(operation):
    """Name the lowest excited critical speed of ``operation`` and how many there are."""
    excited = [r for r in operation.critical_speeds if not r.suppressed]
    if not excited:
        return 'no excited critical speed in range'
    first = excited[0]
    return (f'{len(excited)} excited critical speeds, lowest {first.speed:.4g} rad/s '
            f'(harmonic {first.harmonic} x mode {first.mode_number}, '
            f'{first.frequency_hz:.4g} Hz)')


def margin_summary(margin):
    """Say the worst (nearest-pair) margin at the last speed sample, if there is one."""
    if margin is None:
        return 'no speed sample yet'
    if margin.harmonic == 0:
        return f'at {margin.speed:.4g} rad/s nothing excited'
    return (f'margin {margin.margin_percent:.3g} % {LEVEL_NAMES[margin.level]} at '
            f'{margin.speed:.4g} rad/s (harmonic {margin.harmonic} x mode '
            f'{margin.mode_number})')


class WarningOnce:
    """
    Log a warning once per distinct cause, again only after it changed.

    A revision's warnings (planets that overlap, aliasing, ...) hold as long
    as the parameters that cause them: each text is logged when it first
    appears and forgotten when a revision no longer has it, so that it is
    logged again if it returns. Memory: the current revision's warnings.
    """

    def __init__(self, warn):
        self._warn = warn
        self._active = frozenset()

    def __call__(self, warnings):
        """Log the ``warnings`` (texts) of a new revision that the last one did not have."""
        for text in dict.fromkeys(warnings):
            if text not in self._active:
                self._warn(text)
        self._active = frozenset(warnings)
