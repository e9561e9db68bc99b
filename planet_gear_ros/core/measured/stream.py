# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
A stream of accelerometer chunks and speed samples, tracked in bounded memory.

Alignment with the speed
    A chunk of n samples at f_s ends at its time stamp t_end (its arrival,
    for ``std_msgs/Float64MultiArray``, which has no header): sample k is at
    t_end - (n - 1 - k) / f_s. The speed is interpolated linearly between its
    samples (:class:`~.orders.SpeedTrack`). A chunk waits until a speed
    sample at or after its end has arrived, at most ``max_wait_s`` (then the
    last speed is held over its end: counted as ``speed_held``).
Continuity
    A chunk whose first sample lies within ``max_jitter_s`` of one period
    after the previous chunk's last continues it on the sample clock (the
    arrival jitter is not the DAQ's); one that starts later opens a ``gap``
    (the open order blocks are dropped, tracking restarts); one that starts
    earlier overlaps samples already tracked and is refused as ``late``; a
    change of sample rate opens a gap too, and so does the chunk tracked
    after a late one: the samples refused may lie between the two (a chunk
    refused because the run's first arrival came late), and a chunk that
    only seemed to continue would put the signal after them against the
    angle before them. A chunk older than one still waiting is put before
    it (``reordered``).
Arrival delays
    The sample clock starts at the first chunk's arrival, which comes late
    by that chunk's delay; the speed samples are stamped at their arrival
    too. So that a delayed first chunk does not shift every sample against
    the speed (an error of δ dΩ/dt in the speed of each block), the speed
    is read at the sample times plus the mean lead of the arrivals over the
    sample clock (their mean delay less the first one's; a running mean of
    the last LAG_MEMORY continued chunks, which follows a slow drift of the
    DAQ's clock). The angle is read at the same lead, so that it turns at
    the speed of the block: on the first arrival's clock a delay δ of that
    arrival turns order o by o ρ δ dΩ/dt too fast or slow, a frequency
    error that leaks a line into its neighbours. Where the lead changes,
    the angle goes on from where it was at the last sample: its phase does
    not jump between chunks.
Refused
    Empty chunks, NaN or inf, a wrong layout, a sample rate that is not a
    positive finite number, vibration before any speed sample: each raises
    :class:`VibrationError` naming the topic or parameter and is counted
    per kind in :attr:`VibrationStream.counts`. The stream stays as it was.
Memory
    The waiting chunks (at most ``max_wait_s`` of signal), the speed samples
    they still need (at most ``max_wait_s`` of them without vibration: a
    chunk older than that finds the speed held back from there), two open
    blocks and the run-up bins: bounded by the settings, not by the
    stream's length.
"""

import bisect
import collections
import dataclasses
import math

import numpy as np

from planet_gear_ros.core.measured.orders import SpeedTrack
from planet_gear_ros.core.measured.tracking import OrderTracker
from planet_gear_ros.core.schema import ParameterError

#: Refusal and event kinds counted by :class:`VibrationStream`.
COUNTED = ('accepted', 'empty', 'not_finite', 'layout', 'sample_rate', 'no_speed', 'late',
           'too_long', 'overload', 'reordered', 'gap', 'speed_held', 'speed_refused', 'blocks')
#: Continued chunks whose lead over the sample clock the speed alignment averages.
LAG_MEMORY = 100


class VibrationError(ParameterError):
    """A refused chunk; ``name`` is the topic or parameter, ``kind`` a key of COUNTED."""

    def __init__(self, name, rule, value=dataclasses.MISSING, kind='layout'):
        super().__init__(name, rule, value)
        self.kind = kind


@dataclasses.dataclass(frozen=True)
class StreamSettings:
    """
    How chunks are aligned and tracked.

    Attributes
    ----------
    turns_per_block : int
        B, reference turns per order block (>= 2: lines one order apart
        do not leak); the blocks overlap by half.
    max_jitter_s : float
        A chunk starting within this of where the last ended continues it.
    max_wait_s : float
        Longest a chunk waits for the speed to cover it, s.
    max_chunk_samples : int
        Longest accepted chunk (memory bound of one message).

    """

    turns_per_block: int = 4
    max_jitter_s: float = 0.02
    max_wait_s: float = 1.0
    max_chunk_samples: int = 10 ** 6

    def __post_init__(self):
        b = self.turns_per_block
        if isinstance(b, bool) or not isinstance(b, (int, np.integer)) or not 2 <= b <= 10000:
            raise ParameterError('turns_per_block', 'must be an integer in [2, 10000]', b)
        n = self.max_chunk_samples
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ParameterError('max_chunk_samples', 'must be an integer >= 1', n)
        for name in ('max_jitter_s', 'max_wait_s'):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not 0.0 <= value <= 3600.0:
                raise ParameterError(name, 'must be a number of s in [0, 3600]', value)


def chunk_from_layout(data, dim_labels, dim_sizes, dim_strides, data_offset=0,
                      topic='vibration'):
    """
    Return the samples (n, C) of a ``Float64MultiArray``'s data and layout.

    The first dimension is ``samples``, an optional second ``channels``
    (row-major: the C values of one instant are adjacent).

    Raises
    ------
    VibrationError
        Naming ``topic`` for any other layout, or data too short for it.

    """
    labels = list(dim_labels)
    if labels not in (['samples'], ['samples', 'channels']):
        raise VibrationError(topic, "layout must be dims ['samples'] or ['samples', "
                             "'channels']", labels, 'layout')
    sizes = [int(s) for s in dim_sizes]
    channels = sizes[1] if len(sizes) == 2 else 1
    need = int(data_offset) + sizes[0] * channels
    values = np.asarray(data, dtype=float)
    if channels < 1 or len(values) < need:
        raise VibrationError(topic, f'layout sizes {sizes} at data_offset {data_offset} need '
                             f'{need} values', len(values), 'layout')
    return values[int(data_offset):need].reshape(sizes[0], channels)


class VibrationStream:
    """
    Chunks and speed samples in, order blocks out (:mod:`.tracking`).

    Parameters
    ----------
    lines : OrderLines
    max_speed : float
        ``max_input_speed`` in rad/s.
    settings : StreamSettings, optional
    topic, speed_topic : str
        Named in refusals.
    on_block : callable, optional
        Called with every completed :class:`~.tracking.OrderBlock`
        (e.g. :meth:`~.identify.RunUpBins.add`).

    """

    def __init__(self, lines, max_speed, settings=None, topic='vibration',
                 speed_topic='input_speed', on_block=None):
        self.lines = lines
        self.settings = settings or StreamSettings()
        self.topic = topic
        self.speed = SpeedTrack(lines.reference_per_input, max_speed, speed_topic)
        self.tracker = OrderTracker(lines, self.settings.turns_per_block)
        self.on_block = on_block
        self.counts = collections.Counter({kind: 0 for kind in COUNTED})
        self.last_block = None
        self.channels = None
        self._waiting = []        # (t_end, start, samples, sample_rate), sorted by t_end
        self._end = None          # time of the last tracked sample
        self._rate = None
        self._lag = 0.0           # mean lead of the arrivals over the sample clock, s
        self._lagged = 0          # continued chunks in it
        self._lead = 0.0          # the lead the angle is read at, s
        self._turns = 0.0         # added to the angle read there: no jump where it changed
        self._dropped = False     # a late chunk refused since the last tracked one

    # -- input --------------------------------------------------------------

    def add_speed(self, time_s, speed):
        """Add a speed sample (s, rad/s); return the blocks it completes. Raises SpeedError."""
        try:
            self.speed.add(time_s, speed)
        except ParameterError:
            self.counts['speed_refused'] += 1
            raise
        return self._drain(force=False)

    def add_speeds(self, times, speeds):
        """
        Add speed samples in time order at once (offline); return the completed blocks.

        Refused samples are counted as ``speed_refused`` and skipped.
        """
        refused = self.speed.add_many(times, speeds)
        self.counts['speed_refused'] += refused
        return self._drain(force=False)

    def add_chunk(self, samples, sample_rate, end_s):
        """
        Add one chunk, shape (n,) or (n, C), ending at ``end_s``; return completed blocks.

        Raises
        ------
        VibrationError
            For a refused chunk (counted, the stream unchanged).

        """
        try:
            chunk = self._checked(samples, sample_rate, end_s)
        except VibrationError as error:
            self.counts[error.kind] += 1
            raise
        self.counts['accepted'] += 1
        keys = [item[0] for item in self._waiting]
        place = bisect.bisect_right(keys, chunk[0])
        if place < len(keys):
            self.counts['reordered'] += 1
        self._waiting.insert(place, chunk)
        return self._drain(force=False)

    def flush(self):
        """Track every waiting chunk, holding the last speed; return the completed blocks."""
        return self._drain(force=True)

    # -- internals ----------------------------------------------------------

    def _checked(self, samples, sample_rate, end_s):
        if isinstance(sample_rate, bool) or not isinstance(
                sample_rate, (int, float, np.floating, np.integer)) \
                or not math.isfinite(sample_rate) or sample_rate <= 0:
            raise VibrationError('sample_rate', 'must be a positive finite number of Hz',
                                 sample_rate, 'sample_rate')
        x = np.asarray(samples, dtype=float)
        if x.ndim == 1:
            x = x[:, None]
        if x.ndim != 2:
            raise VibrationError(self.topic, 'samples must be 1-D or (samples, channels)',
                                 x.shape, 'layout')
        if x.shape[0] == 0 or x.shape[1] == 0:
            raise VibrationError(self.topic, 'chunk is empty', x.shape, 'empty')
        if x.shape[0] > self.settings.max_chunk_samples:
            raise VibrationError(self.topic, 'chunk exceeds max_chunk_samples = '
                                 f'{self.settings.max_chunk_samples}', x.shape[0], 'too_long')
        if self.channels is not None and x.shape[1] != self.channels:
            raise VibrationError(self.topic, f'has {x.shape[1]} channels, the stream has '
                                 f'{self.channels}', x.shape[1], 'layout')
        bad = ~np.isfinite(x)
        if bad.any():
            raise VibrationError(self.topic, f'chunk has {int(bad.sum())} NaN or inf '
                                 'samples', int(bad.argmax()), 'not_finite')
        if isinstance(end_s, bool) or not isinstance(
                end_s, (int, float, np.floating, np.integer)) or not math.isfinite(end_s):
            raise VibrationError(self.topic, 'needs a finite time stamp in s', end_s, 'layout')
        if not len(self.speed):
            raise VibrationError(self.topic, f'no speed sample on {self.speed.topic} yet: the '
                                 'orders need the speed', None, 'no_speed')
        start = end_s - (x.shape[0] - 1) / sample_rate
        if self._end is not None and start < self._end + 1.0 / sample_rate \
                - self.settings.max_jitter_s:
            self._dropped = True
            raise VibrationError(self.topic, 'chunk starts before the last tracked sample at '
                                 f'{self._end:.9g} s (late or overlapping)', start, 'late')
        self.channels = x.shape[1]
        return (float(end_s), start, x, float(sample_rate))

    def _drain(self, force):
        done = []
        while self._waiting:
            end, start, x, rate = self._waiting[0]
            covered = self.speed.last_time is not None and \
                self.speed.last_time >= self._tracked_end(end, start, rate)
            waited = self._waiting[-1][0] - self._waiting[0][1] > self.settings.max_wait_s
            if not (covered or waited or force):
                break
            self._waiting.pop(0)
            if not covered:
                self.counts['speed_held'] += 1
            done.extend(self._track(start, x, rate))
        # The next chunk may be read up to its lead (and jitter) before where it starts.
        early = min(self._lag, 0.0) - self.settings.max_jitter_s
        if self._waiting:
            self.speed.prune(self._waiting[0][1] + early)
        elif self.speed.last_time is not None:
            # Bounded without vibration too: a chunk older than max_wait_s
            # finds the speed held back from there.
            recent = self.speed.last_time - self.settings.max_wait_s
            self.speed.prune(recent if self._end is None else max(self._end + early, recent))
        return done

    def _tracked_end(self, end, start, rate):
        """Return the latest time the speed is read at for a chunk (its clock's end, lagged)."""
        expected = None if self._end is None else self._end + 1.0 / rate
        if expected is None or rate != self._rate or self._dropped or \
                abs(start - expected) > self.settings.max_jitter_s:
            return end
        clock_end = expected + (end - start)
        return max(clock_end, clock_end + self._lag)

    def _track(self, start, x, rate):
        n = x.shape[0]
        jitter = self.settings.max_jitter_s
        dropped, self._dropped = self._dropped, False
        if self._end is not None and rate == self._rate and not dropped \
                and abs(start - (self._end + 1.0 / rate)) <= jitter:
            arrival, start = start, self._end + 1.0 / rate   # the sample clock
            self._lagged += 1
            self._lag += (arrival - start - self._lag) / min(self._lagged, LAG_MEMORY)
        elif self._end is not None and start < self._end + 1.0 / rate - jitter:
            # A reordered chunk that lost its place to a forced drain.
            self.counts['late'] += 1
            self._dropped = True
            return []
        else:
            if self._end is not None:
                self.counts['gap'] += 1
                self.tracker.restart()
            self._lag, self._lagged = 0.0, 0
            self._lead = self._turns = 0.0
        # Below a hundredth of a sample (a file's chunks: rounding) the lead is none.
        lead = self._lag if abs(self._lag) * rate > 0.01 else 0.0
        if lead != self._lead:
            # The angle at the last sample read at the new lead, moved back to what it was.
            was, now = self.speed.angle([self._end + self._lead, self._end + lead])[0]
            self._turns += was - now
            self._lead = lead
        times = start + np.arange(n) / rate
        self._end, self._rate = times[-1], rate
        angle, speed = self.speed.angle(times + lead)
        if self._turns:
            angle = angle + self._turns
        blocks = self.tracker.add(times, angle, speed, x, rate)
        self.counts['blocks'] += len(blocks)
        for block in blocks:
            self.last_block = block
            if self.on_block is not None:
                self.on_block(block)
        return blocks
