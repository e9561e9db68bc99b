# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Columns handed to Rerun's ``send_columns`` without copies or per-row Python work.

``rr.Scalars.columns`` and ``rr.Transform3D.columns`` flatten and convert
their input on every call, which costs about as much as Rerun's own encoding
of the data. Here a C-contiguous array becomes one Arrow array (zero-copy)
and the row offsets are cached, so the logging thread is left with Rerun's
share of the work. The response logging and the ceiling of benchmark 4 use
these same helpers.
"""

import functools
import time

import numpy as np

WALL_TIMELINE = 'wall_time'


class _Flat:
    """A C-contiguous array as one Arrow array (fixed-size lists of ``width``)."""

    __slots__ = ('values', 'width')

    def __init__(self, values, width):
        self.values = values
        self.width = width

    def as_arrow_array(self):
        import pyarrow as pa
        flat = pa.array(self.values.reshape(-1))
        return flat if self.width is None else pa.FixedSizeListArray.from_arrays(flat,
                                                                                 self.width)


@functools.lru_cache(maxsize=64)
def _offsets(rows, per_row):
    return np.arange(0, rows * per_row + 1, per_row, dtype=np.int32)


def times_ns(first, count, sample_rate_hz):
    """Exact times of samples ``first``.. as integer ns (float seconds would be truncated)."""
    times = np.arange(first, first + count, dtype=np.float64)
    times *= 1e9 / sample_rate_hz
    return np.rint(times, out=times).astype(np.int64).view('timedelta64[ns]')


def indexes(rr, times, revision):
    """Time columns of rows at ``times`` (timedelta64[ns]) of ``revision``."""
    return [rr.TimeColumn('sim_time', duration=times),
            rr.TimeColumn('revision', sequence=np.full(len(times), revision, np.int64))]


def one_row(rr, rec, entity, revision, archetype, *extra):
    """
    Log ``archetype`` (and ``extra``) as one row at sim_time 0 of ``revision``, at this wall_time.

    A revision's header is not a function of time: on each of the node's
    timelines it shows from its revision on (``sim_time`` from 0,
    ``wall_time`` from the moment it was logged), whichever the time panel
    shows.
    """
    # Through the stream's batcher: one chunk per entity and flush instead
    # of one per call (send_columns costs Rerun ~2 ms a call, whatever its size).
    rec.set_time('sim_time', duration=0)
    rec.set_time('revision', sequence=revision)
    rec.set_time(WALL_TIMELINE, timestamp=time.time())
    try:
        rec.log(entity, archetype, *extra)
    finally:
        rec.reset_time()


def scalars(rr, values):
    """
    Return the ``Scalars`` column of ``values``: one row per line, one series per column.

    Parameters
    ----------
    rr : module
        ``rerun``.
    values : ndarray, shape (T, k)
        float64, C-contiguous (copied once if it is not).

    """
    values = np.ascontiguousarray(values, dtype=np.float64)
    rows, width = values.shape
    return [rr.ComponentColumn(rr.Scalars.descriptor_scalars(), _Flat(values, None),
                               offsets=_offsets(rows, width))]


def transforms(rr, translation, quaternion):
    """
    Return the ``Transform3D`` columns of one body: a translation and a rotation per row.

    Parameters
    ----------
    rr : module
        ``rerun``.
    translation : ndarray, shape (F, 3)
        In m (converted to float32, Rerun's type).
    quaternion : ndarray, shape (F, 4)
        (x, y, z, w).

    """
    rows = len(translation)
    offsets = _offsets(rows, 1)
    return [rr.ComponentColumn(rr.Transform3D.descriptor_translation(),
                               _Flat(np.ascontiguousarray(translation, np.float32), 3),
                               offsets=offsets),
            rr.ComponentColumn(rr.Transform3D.descriptor_quaternion(),
                               _Flat(np.ascontiguousarray(quaternion, np.float32), 4),
                               offsets=offsets)]
