# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The worker of :class:`~.streams.RerunOutput`: its thread and the sinks it holds.

The order of logging, the limits and the failures are described in
:mod:`.streams`; this module holds the thread's loop, the streaming of one
revision part by part, the operating point, and opening and finalising the
sinks. What waits for the thread is :class:`~.pending.Pending`.
"""

import subprocess
import threading
import time

from planet_gear_ros.recording_policy import SINK_SETTINGS
from planet_gear_ros.rerun_output.blueprint import blueprint
from planet_gear_ros.rerun_output.mode_shapes import mode_views
from planet_gear_ros.rerun_output.operating_point import log_operating_point
from planet_gear_ros.rerun_output.revision_entities import drawing_extent, RevisionLog
from planet_gear_ros.rerun_output.transport import sinks
from planet_gear_ros.rerun_output.transport.sinks import (failure_message, load_rerun, open_sink,
                                                          quarantine, stalled_reason,
                                                          write_failure)
from planet_gear_ros.rerun_output.transport.viewer import (kill_group, SinkError, SPAWN_TIMEOUT_S,
                                                           viewer_exit_reason)

# Operating points are flushed at most this often (s).
POINT_FLUSH_INTERVAL_S = 1.0


def layout_of(parameters, spectrum, kind):
    """
    Return what a sink's blueprint is made of (:func:`.blueprint.blueprint`'s arguments).

    The drawing's fixed range follows the gearbox's size; a file's Modes tab
    names each view by its mode's frequency, class and wave number (other
    sinks have no Modes tab, see :meth:`Worker._open`).
    """
    return (drawing_extent(parameters),
            tuple(mode_views(parameters, spectrum)) if kind == 'file' else ())


_NOTHING = object()


class Worker:
    """
    One thread that logs what waits in ``pending`` to the sinks it opens.

    Parameters
    ----------
    pending : Pending
        Its queue, shared with the caller (:class:`~.streams.RerunOutput`).
    warn, info : callable
        ``warn(str)``: a failure; ``info(str)``: a sink opened or closed.
    flush_timeout_s : float
        Longest wait for one part to reach a sink before the sink counts as
        failed.
    revision_limit : int
        Revisions one recording file holds.
    files : FileRules or None
        The rules of recording files (:class:`~.sinks.FileRules`).
    recording_id : str
        The recording id every stream shares.

    """

    def __init__(self, pending, warn, info, flush_timeout_s, revision_limit, files,
                 recording_id):
        self._pending = pending
        self._warn = warn
        self._info = info
        self._flush_timeout_s = flush_timeout_s
        self._revision_limit = revision_limit
        self._files = files
        self._recording_id = recording_id
        self._settings = {kind: _NOTHING for kind, _ in SINK_SETTINGS}
        self._sinks = {}
        self._warned = set()
        self._healthy_close = True
        self._point_flushed_s = -float('inf')
        self._thread = threading.Thread(target=self._run, name='rerun-output', daemon=True)

    def start(self):
        """Start the thread."""
        self._thread.start()

    def join(self, timeout_s):
        """Wait for the thread to end (after a close request); False if it still runs."""
        self._thread.join(timeout_s)
        return not self._thread.is_alive()

    @property
    def has_sinks(self):
        """Return True while a sink is open."""
        return bool(self._sinks)

    @property
    def healthy(self):
        """Return False once a sink failed or did not finalise."""
        return self._healthy_close

    def report(self, kind, message, key=None):
        """Count a failure of ``kind``; warn once per ``key``."""
        self._pending.count_failure(kind)
        key = key or (kind, message)
        if key not in self._warned:
            self._warned.add(key)
            self._warn(message)

    def _fail(self, sink, kind, reason):
        """Drop ``sink`` after a failure, quarantining its stream."""
        if sink.viewer is not None:
            # A viewer without a display may exit only after it was connected:
            # its stream breaks first, and the rerun wrapper process ends a
            # moment after the native viewer (later on a loaded machine).
            try:
                sink.viewer.wait(self._remaining(SPAWN_TIMEOUT_S))
                reason = viewer_exit_reason(sink.viewer, sink.viewer_log)
            except subprocess.TimeoutExpired:
                pass
        self._sinks.pop(sink.kind, None)
        quarantine(sink.stream)
        sink.release()
        kill_group(sink.viewer)
        self._healthy_close = False
        self.report(kind, failure_message(sink.kind, sink.setting, reason),
                    key=(sink.parameter, sink.setting, kind))

    def _superseded(self):
        """Return True when a newer revision, a close or a changed open sink waits."""
        with self._pending.condition:
            return self._pending.closing or any(
                not job.reconfigure or self._changes_open_sink(job)
                for job in self._pending.jobs)

    def _changes_open_sink(self, job):
        # Clearing or moving rerun_recording_path stops the stream to the
        # old file at the next part (a newly added sink cuts nothing short).
        return any(getattr(job.revision.parameters, name) != self._settings[kind]
                   for kind, name in SINK_SETTINGS if kind in self._sinks)

    def _remaining(self, timeout_s):
        """``timeout_s``, shortened to what is left before the close deadline."""
        deadline = self._pending.close_deadline
        if deadline is None:
            return timeout_s
        return max(min(timeout_s, deadline - time.monotonic()), 0.05)

    def _run(self):
        while True:
            jobs = self._pending.take()
            if jobs is None:
                break
            try:
                if jobs:
                    self._process(jobs)
                else:
                    self._log_waiting()
            except Exception as error:  # noqa: B902 - the worker must survive any bug
                what = (f'revision {jobs[-1].revision.number}' if jobs
                        else 'the operating point or a queued entry')
                self.report('internal', f'rerun: logging {what} failed: '
                            f'{type(error).__name__}: {error}')
            finally:
                self._pending.done()
        # What was handed over before close (a fit result) still goes into the files.
        self._log_extras()
        for sink in list(self._sinks.values()):
            self._finalise(sink)
        self._pending.done()

    def _each_sink(self, action, kinds):
        """Run ``action(sink)`` on the sinks of ``kinds``; one that raises fails and is dropped."""
        for sink in [s for kind, s in list(self._sinks.items()) if kind in kinds]:
            try:
                action(sink)
            except RuntimeError as error:
                reason = (stalled_reason(sink.setting, error) if sink.kind == 'file'
                          else str(error).splitlines()[0])
                self._fail(sink, write_failure(sink.kind), reason)
        return bool(kinds & set(self._sinks))

    def _flush(self, sink):
        sink.stream.flush(timeout_sec=self._remaining(self._flush_timeout_s))
        if sink.over_budget():
            size = sink.size()
            self._finalise(sink)
            self.report('file_limit', f'rerun_recording_path: {sink.setting} reached '
                        f'{size} bytes, the most it may hold (rerun_recording_max_mb, '
                        'rerun_recording_dir_max_mb); it is finalised and recording stops '
                        'until rerun_recording_path changes', key=('file_limit', sink.setting))

    def _check_limit(self):
        """Finalise the recording file once it holds the most revisions it may."""
        full = self._sinks.get('file')
        if full is not None and full.revisions >= self._revision_limit:
            self._finalise(full)
            self._warn(f'rerun_recording_path: {full.setting} holds {full.revisions} '
                       'revisions, the most one recording may hold; it is finalised and '
                       'recording stops until rerun_recording_path changes')

    def _header(self, rr, log, kinds, reuse_modes=True):
        """
        Log the header of ``log`` to the sinks of ``kinds``; False if none is left.

        ``reuse_modes`` False: the mode shapes are logged even where the
        file shows them already (older revisions' headers follow, which may
        draw otherwise at revisions before this one).
        """
        self._check_limit()

        def header(sink):
            sink.planets = log.header(rr, sink.stream, sink.planets)
            # Only files carry the Modes tab (see _open): a viewer would get
            # entities no view of its blueprint shows.
            if sink.kind == 'file':
                # An older revision logged late leaves the newest's names.
                if sink.modes is None or log.number > sink.modes[0]:
                    sink.latest_layout = layout_of(log.parameters, log.shapes.spectrum, 'file')
                sink.modes = log.mode_shapes(rr, sink.stream,
                                             sink.modes if reuse_modes else None)
            sink.revisions += 1
        return self._each_sink(header, kinds)

    def _process(self, jobs):
        """Log the newest of ``jobs`` in full and the headers of the older ones."""
        settings = {tuple(getattr(job.revision.parameters, name) for _, name in SINK_SETTINGS)
                    for job in jobs}
        if len(settings) > 1:
            # The sinks change within the queue (a path set to '' and back
            # starts a new file): each job goes to the sinks of its time.
            for number, job in enumerate(jobs):
                if any(not later.reconfigure for later in jobs[number + 1:]):
                    self._header_only(job)
                else:
                    self._process([job])
            return
        opened = self._configure(jobs[-1].revision)
        full = [job for job in jobs if not job.reconfigure]
        if full:
            lead, skipped, kinds = full[-1], full[:-1], set(self._sinks)
        else:                           # only sinks changed: the new ones get the revision
            lead, skipped, kinds = jobs[-1], [], opened
        if not kinds:
            return
        rr = load_rerun()
        log = RevisionLog(lead.revision)
        parts = log.parts()
        first = next(parts)
        self._check_limit()
        kinds &= set(self._sinks)

        def first_samples(sink):
            log.series_settings(rr, sink.stream)
            log.send(rr, sink.stream, first)
            self._flush(sink)

        if not self._each_sink(first_samples, kinds):
            return
        self._pending.first_samples_logged(None if lead.reconfigure else lead.revision.number)
        if not self._header(rr, log, kinds, reuse_modes=not skipped):
            return
        for job in skipped:
            if not self._header(rr, RevisionLog(job.revision), kinds):
                return
            self._pending.count('revisions_logged')
            self._pending.count('revisions_superseded')
        # Each revision's header is flushed, as its response is: a sink that broke
        # is noticed within the revision that broke it.
        if not self._each_sink(self._flush, kinds):
            return
        self._stream(rr, log, parts, kinds)

    def _header_only(self, job):
        """Configure the sinks of ``job`` and log its header only (a newer one is queued)."""
        opened = self._configure(job.revision)
        kinds = opened if job.reconfigure else set(self._sinks)
        if not kinds:
            return
        if self._header(load_rerun(), RevisionLog(job.revision), kinds):
            self._pending.count('revisions_logged')
            self._pending.count('revisions_superseded')
            self._each_sink(self._flush, kinds)

    def _stream(self, rr, log, parts, kinds):
        """Send the rest of the response part by part, each flushed; stop when superseded."""
        part = next(parts, None)
        while part is not None:
            if self._superseded():
                self._pending.count('revisions_superseded')
                return
            if not self._each_sink(lambda sink: log.send(rr, sink.stream, part), kinds):
                return
            self._pending.count('chunks_logged')
            if self._superseded():              # the newer one's first flush covers this part
                self._pending.count('revisions_superseded')
                return
            part = next(parts, None)            # computed while Rerun encodes the last
            if part is not None and self._superseded():
                continue                        # stops at the top, without waiting
            if not self._each_sink(self._flush, kinds):
                return
            self._log_waiting()

    def _log_waiting(self):
        """Log what waits beside the revisions: ``submit_log`` entries, the operating point."""
        self._log_extras()
        self._log_point()

    def _log_extras(self):
        """Log the entries of ``submit_log`` to every open sink (rerun unused while none is)."""
        while True:
            log = self._pending.take_extra()
            if log is None:
                return
            if not self._sinks:
                continue
            rr = load_rerun()

            def step(sink, log=log):
                log(rr, sink.stream)
                self._flush(sink)
            self._each_sink(step, set(self._sinks))

    def _log_point(self):
        """Log the waiting operating point (if any) to every open sink."""
        point = self._pending.take_point()
        if point is None or self._pending.is_closing() or not self._sinks:
            return
        rr = load_rerun()
        # A flush per point (20 Hz) costs the node several % of a core under
        # a 1 kHz speed stream; once a second still finds a failed sink.
        now = time.monotonic()
        flush = now - self._point_flushed_s >= POINT_FLUSH_INTERVAL_S
        if flush:
            self._point_flushed_s = now

        def log(sink):
            log_operating_point(rr, sink.stream, *point)
            if flush:
                self._flush(sink)
        self._each_sink(log, set(self._sinks))

    def _configure(self, revision):
        """Open, close or replace the sinks whose parameters changed; return the opened kinds."""
        parameters = revision.parameters
        opened = set()
        for kind, name in SINK_SETTINGS:
            setting = getattr(parameters, name)
            if setting == self._settings[kind]:
                continue
            self._settings[kind] = setting
            old = self._sinks.pop(kind, None)
            if old is not None:
                self._finalise(old)
            # While closing only files open (fast), so that queued headers
            # still reach a newly set path; a url may block for seconds.
            if setting and (kind == 'file' or not self._pending.is_closing()):
                # A viewer that does not answer blocks connect_grpc for good
                # when the blueprint holds the Modes tab (seen with 15 views):
                # files only get it.
                layout = layout_of(parameters, revision.at_speed or revision.spectrum, kind)
                self._open(kind, setting, blueprint(*layout))
                if kind in self._sinks:
                    self._sinks[kind].layout = layout
                    opened.add(kind)
        return opened

    def _open(self, kind, setting, layout):
        rr = load_rerun()
        try:
            sink = open_sink(rr, kind, setting, layout, self._recording_id,
                             self._files)
        except SinkError as error:
            self.report(f'{kind}_open', failure_message(kind, setting, str(error)),
                        key=(dict(SINK_SETTINGS)[kind], setting, 'open'))
            return
        self._sinks[kind] = sink
        self._info(f'{sink.parameter}: {"writing" if kind == "file" else "streaming to"} '
                   f'{setting if kind != "spawn" else "a viewer"}')

    def _finalise(self, sink):
        """Flush and disconnect a healthy sink (footer for files), within the timeouts."""
        try:
            if sink.latest_layout not in (None, sink.layout):
                # A file opens with the last blueprint sent: the Modes tab then
                # names the views as its last revision's modes. Once, at the
                # end: each blueprint sent holds ~1.6 MB of this process for good.
                sink.stream.send_blueprint(blueprint(*sink.latest_layout), make_active=True,
                                           make_default=True)
            sink.stream.flush(timeout_sec=self._remaining(self._flush_timeout_s))
        except RuntimeError as error:
            self._fail(sink, write_failure(sink.kind), str(error).splitlines()[0])
            return
        if not sinks.disconnect(sink.stream, self._remaining(self._flush_timeout_s)):
            self._fail(sink, 'finalise', 'finalising did not complete')
            return
        kill_group(sink.viewer)
        sink.release()
        self._sinks.pop(sink.kind, None)
        self._info(f'{sink.parameter}: closed '
                   f'{sink.setting if sink.kind != "spawn" else "the viewer"}')
