# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Read Rerun recordings (.rrd) back in tests, with ``rerun.chunk.RrdReader``.

rerun-sdk 0.41 has no ``rerun.dataframe``; these helpers walk the chunks of
a file. Files without a footer (e.g. written by ``rerun --save``) are read
too (RrdReader warns; the warning is silenced here).
"""

import warnings

import numpy as np


def _chunks(path, entity=None):
    from rerun.chunk import RrdReader
    with warnings.catch_warnings():
        warnings.simplefilter('ignore')
        reader = RrdReader(str(path))
        stream = reader.stream()
        if entity is not None:
            stream = stream.filter(content=entity)
        chunks = list(stream)
    return [c for c in chunks if entity is None or c.entity_path == entity]


def _entity(entity):
    return '/' + entity.lstrip('/')


def entity_paths(path):
    """Return the set of entity paths (with leading ``/``) in the recording."""
    return {chunk.entity_path for chunk in _chunks(path)}


def read_scalars(path, entity, timeline='sim_time'):
    """
    Return (times, values) of a ``Scalars`` entity, sorted by ``timeline``.

    Parameters
    ----------
    path : str or os.PathLike
        The .rrd file.
    entity : str
        Entity path, with or without the leading ``/``.
    timeline : str
        ``'sim_time'`` (values as timedelta64[ns]) or ``'revision'`` (int64).

    Returns
    -------
    times : ndarray, shape (T,)
    values : ndarray, shape (T,) for one scalar per row, else (T, k)

    """
    rows = read_rows(path, entity, 'Scalars:scalars', timeline)
    if not rows:
        raise KeyError(f'no Scalars for {entity} on timeline {timeline}')
    times = np.array([t for t, _ in rows])
    values = np.array([v for _, v in rows], dtype=float)
    return times, (values[:, 0] if values.shape[1] == 1 else values)


def read_rows(path, entity, column, timeline='sim_time'):
    """
    Return [(time, value), ...] of one component column, stable-sorted by time.

    Parameters
    ----------
    path : str or os.PathLike
        The .rrd file.
    entity : str
        Entity path, with or without the leading ``/``.
    column : str
        Component column, e.g. ``'BarChart:values'``, ``'TextDocument:text'``.
    timeline : str
        Timeline of the returned times; static rows are skipped.

    """
    rows = []
    for chunk in _chunks(path, _entity(entity)):
        if chunk.is_static:
            continue
        batch = chunk.to_record_batch()
        if column not in batch.schema.names or timeline not in batch.schema.names:
            continue
        times = batch.column(timeline).to_numpy()
        values = batch.column(column).to_pylist()
        rows += [(t, v) for t, v in zip(times, values) if v is not None]
    order = np.argsort(np.array([t for t, _ in rows]), kind='stable') if rows else []
    return [rows[i] for i in order]


def read_static(path, entity, column):
    """Return the last static value of ``column`` on ``entity`` (None if absent)."""
    value = None
    for chunk in _chunks(path, _entity(entity)):
        batch = chunk.to_record_batch()
        if chunk.is_static and column in batch.schema.names:
            value = batch.column(column).to_pylist()[-1]
    return value


def tensor_values(cell):
    """Return the 1-D buffer of a tensor cell (``BarChart:values``) as float array."""
    (tensor,) = cell
    return np.asarray(tensor['buffer'], dtype=float)


def blueprint_values(path):
    """
    Return {(entity, component): value} of the blueprint the viewer opens ``path`` with.

    That is the last one sent (a node's file gets one per layout its
    revisions need); a chunk id starts with the nanoseconds of its making.
    """
    from rerun.chunk import RrdReader
    reader = RrdReader(str(path))
    store = max(reader.blueprints(), key=lambda store: max(
        chunk.id.removeprefix('chunk_')[:16] for chunk in reader.stream(store=store)))
    found = {}
    for chunk in reader.stream(store=store):
        batch = chunk.to_record_batch()
        for name in batch.schema.names:
            if ':' in name:
                found[(chunk.entity_path, name)] = batch.column(name).to_pylist()[-1]
    return found
