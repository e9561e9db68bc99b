# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""``python -m planet_gear_ros record``: one revision to a finalised ``.rrd`` file."""

import os
import uuid

from planet_gear_ros.core.forced.operating import forced_operation
from planet_gear_ros.core.revision import compute_revision
from planet_gear_ros.core.schema import ParameterError
from planet_gear_ros.rerun_output.blueprint import blueprint
from planet_gear_ros.rerun_output.mode_shapes import mode_views
from planet_gear_ros.rerun_output.order_curves import log_order_curves
from planet_gear_ros.rerun_output.revision_entities import drawing_extent, RevisionLog
from planet_gear_ros.rerun_output.transport.sinks import (disconnect, FLUSH_TIMEOUT_S, load_rerun,
                                                          new_stream, os_reason, quarantine,
                                                          stalled_reason)


def record_file(parameters, path, flush_timeout_s=FLUSH_TIMEOUT_S):
    """
    Write revision 0 of ``parameters`` to a new, finalised recording at ``path``.

    What the node logs for a revision: the response, the header, the
    Campbell diagram, the sensitivity heat map and the predicted order
    curves (where the revision has a forced response).

    Parameters
    ----------
    parameters : Parameters
        The gearbox and response parameters.
    path : str or os.PathLike
        The ``.rrd`` file to create (overwritten if it exists).
    flush_timeout_s : float
        Longest wait for the data of one part to be written.

    Returns
    -------
    list of str
        The response's warnings (aliasing), also in the ``parameters`` table.

    Raises
    ------
    ParameterError
        ``rerun_recording_path`` when the file cannot be written.
    UnstableError
        If the gearbox has no static equilibrium.

    """
    # The record is the sink, which no rerun_* setting says: the response is simulated.
    revision = compute_revision(parameters, simulated=True)
    rr = load_rerun()
    stream = new_stream(rr, f'record-{uuid.uuid4().hex[:12]}')
    modes = mode_views(parameters, revision.at_speed or revision.spectrum)
    try:
        stream.save(os.fspath(path),
                    default_blueprint=blueprint(drawing_extent(parameters), modes))
    except RuntimeError as error:
        raise ParameterError('rerun_recording_path',
                             f'cannot write {path}: {os_reason(error)}') from None
    log = RevisionLog(revision)
    parts = log.parts()
    try:
        log.series_settings(rr, stream)
        log.send(rr, stream, next(parts))
        log.header(rr, stream)
        log.mode_shapes(rr, stream)
        forced = forced_operation(revision, lambda reason: None)
        if forced is not None:
            log_order_curves(rr, stream, 0, forced.run, forced.peaks)
        part = next(parts, None)
        while part is not None:
            log.send(rr, stream, part)
            part = next(parts, None)            # computed while Rerun encodes
            stream.flush(timeout_sec=flush_timeout_s)
    except RuntimeError as error:
        quarantine(stream)
        raise ParameterError('rerun_recording_path',
                             f'cannot write {path}: {stalled_reason(path, error)}') from None
    if not disconnect(stream, flush_timeout_s):
        quarantine(stream)
        raise ParameterError('rerun_recording_path',
                             f'cannot write {path}: finalising the file did not complete')
    return log.warnings
