# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The worker side of :class:`~.streams.RerunOutput`: what its thread does with the queue.

The order of logging, the limits and the failures are described in
:mod:`.streams`; this module holds the thread's loop, the streaming of one
revision part by part, the operating point, and opening and finalising the
sinks.
"""

import subprocess
import time

from planet_gear_ros.core.response import response_plan
from planet_gear_ros.rerun_output.transport import sinks
from planet_gear_ros.rerun_output.layout import drawing_extent, RevisionLog
from planet_gear_ros.rerun_output.operating_point import log_operating_point
from planet_gear_ros.rerun_output.transport.sinks import (failure_message, load_rerun, open_sink,
                                                          quarantine, SETTINGS, stalled_reason,
                                                          write_failure)
from planet_gear_ros.rerun_output.transport.viewer import (kill_group, SinkError, SPAWN_TIMEOUT_S,
                                                           viewer_exit_reason)
from planet_gear_ros.rerun_output.views import blueprint

# Operating points are flushed at most this often (s).
POINT_FLUSH_INTERVAL_S = 1.0


class Worker:
    """
    The worker thread's methods; :class:`~.streams.RerunOutput` sets up the state.

    Expects ``_condition``, ``_jobs``, ``_point``, ``_extras``, ``_point_flushed_s``,
    ``_busy``, ``_closing``, ``_close_deadline``, ``_settings``, ``_sinks``,
    ``_warned``, ``_healthy_close``, ``_stats``, ``_first_samples``,
    ``_warn``, ``_info``, ``_flush_timeout_s``, ``_revision_limit``,
    ``_files`` (:class:`~.sinks.FileRules`) and ``_recording_id``.
    """

    def _report(self, kind, message, key=None):
        """Count a failure of ``kind``; warn once per ``key``."""
        with self._condition:
            failures = self._stats['failures']
            failures[kind] = failures.get(kind, 0) + 1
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
        self._report(kind, failure_message(sink.kind, sink.setting, reason),
                     key=(sink.parameter, sink.setting, kind))

    def _superseded(self):
        """Return True when a newer revision, a close or a changed open sink waits."""
        with self._condition:
            return self._closing or any(
                not job.reconfigure or self._changes_open_sink(job) for job in self._jobs)

    def _changes_open_sink(self, job):
        # Clearing or moving rerun_recording_path stops the stream to the
        # old file at the next part (a newly added sink cuts nothing short).
        return any(getattr(job.parameters, name) != self._settings[kind]
                   for kind, name in SETTINGS if kind in self._sinks)

    def _closing_now(self):
        with self._condition:
            return self._closing

    def _remaining(self, timeout_s):
        """``timeout_s``, shortened to what is left before the close deadline."""
        if self._close_deadline is None:
            return timeout_s
        return max(min(timeout_s, self._close_deadline - time.monotonic()), 0.05)

    def _count(self, name, number=1):
        with self._condition:
            self._stats[name] += number

    def _run(self):
        while True:
            with self._condition:
                while (not self._jobs and not self._closing and self._point is None
                       and not self._extras):
                    self._condition.wait()
                if not self._jobs and self._closing:
                    break
                jobs = list(self._jobs)
                self._jobs.clear()
                self._busy = True
            try:
                if jobs:
                    self._process(jobs)
                else:
                    self._log_waiting()
            except Exception as error:  # noqa: B902 - the worker must survive any bug
                what = (f'revision {jobs[-1].revision}' if jobs
                        else 'the operating point or a queued entry')
                self._report('internal', f'rerun: logging {what} failed: '
                             f'{type(error).__name__}: {error}')
            finally:
                with self._condition:
                    self._busy = False
                    self._condition.notify_all()
        # What was handed over before close (a fit result) still goes into the files.
        self._log_extras()
        for sink in list(self._sinks.values()):
            self._finalise(sink)
        with self._condition:
            self._busy = False
            self._condition.notify_all()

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
            self._report('file_limit', f'rerun_recording_path: {sink.setting} reached '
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

    def _header(self, rr, log, kinds):
        """Log the header of ``log`` to the sinks of ``kinds``; False if none is left."""
        self._check_limit()

        def header(sink):
            sink.planets = log.header(rr, sink.stream, sink.planets)
            sink.revisions += 1
        return self._each_sink(header, kinds)

    @staticmethod
    def _log(job):
        plan = job.plan or response_plan(job.parameters, job.spectrum)
        return RevisionLog(job.revision, job.parameters, job.spectrum, plan,
                           operation=job.operation, sensitivities=job.sensitivities)

    def _process(self, jobs):
        """Log the newest of ``jobs`` in full and the headers of the older ones."""
        settings = {tuple(getattr(job.parameters, name) for _, name in SETTINGS)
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
        opened = self._configure(jobs[-1].parameters)
        full = [job for job in jobs if not job.reconfigure]
        if full:
            lead, skipped, kinds = full[-1], full[:-1], set(self._sinks)
        else:                           # only sinks changed: the new ones get the revision
            lead, skipped, kinds = jobs[-1], [], opened
        if not kinds:
            return
        rr = load_rerun()
        log = self._log(lead)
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
        with self._condition:
            self._stats['revisions_logged'] += 1
            self._stats['chunks_logged'] += 1
            if not lead.reconfigure:
                self._first_samples = (lead.revision, time.monotonic())
            self._condition.notify_all()
        if not self._header(rr, log, kinds):
            return
        for job in skipped:
            if not self._header(rr, self._log(job), kinds):
                return
            self._count('revisions_logged')
            self._count('revisions_superseded')
        # Each revision's header is flushed, as its response is: a sink that broke
        # is noticed within the revision that broke it.
        if not self._each_sink(self._flush, kinds):
            return
        self._stream(rr, log, parts, kinds)

    def _header_only(self, job):
        """Configure the sinks of ``job`` and log its header only (a newer one is queued)."""
        opened = self._configure(job.parameters)
        kinds = opened if job.reconfigure else set(self._sinks)
        if not kinds:
            return
        if self._header(load_rerun(), self._log(job), kinds):
            self._count('revisions_logged')
            self._count('revisions_superseded')
            self._each_sink(self._flush, kinds)

    def _stream(self, rr, log, parts, kinds):
        """Send the rest of the response part by part, each flushed; stop when superseded."""
        part = next(parts, None)
        while part is not None:
            if self._superseded():
                self._count('revisions_superseded')
                return
            if not self._each_sink(lambda sink: log.send(rr, sink.stream, part), kinds):
                return
            self._count('chunks_logged')
            if self._superseded():              # the newer one's first flush covers this part
                self._count('revisions_superseded')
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
            with self._condition:
                if not self._extras:
                    return
                log = self._extras.popleft()
            if not self._sinks:
                continue
            rr = load_rerun()

            def step(sink, log=log):
                log(rr, sink.stream)
                self._flush(sink)
            self._each_sink(step, set(self._sinks))

    def _log_point(self):
        """Log the waiting operating point (if any) to every open sink."""
        with self._condition:
            point, self._point = self._point, None
        if point is None or self._closing_now() or not self._sinks:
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

    def _configure(self, parameters):
        """Open, close or replace the sinks whose parameters changed; return the opened kinds."""
        opened = set()
        for kind, name in SETTINGS:
            setting = getattr(parameters, name)
            if setting == self._settings[kind]:
                continue
            self._settings[kind] = setting
            old = self._sinks.pop(kind, None)
            if old is not None:
                self._finalise(old)
            # While closing only files open (fast), so that queued headers
            # still reach a newly set path; a url may block for seconds.
            if setting and (kind == 'file' or not self._closing_now()):
                self._open(kind, setting, drawing_extent(parameters))
                if kind in self._sinks:
                    opened.add(kind)
        return opened

    def _open(self, kind, setting, extent):
        rr = load_rerun()
        try:
            sink = open_sink(rr, kind, setting, blueprint(extent), self._recording_id,
                             self._files)
        except SinkError as error:
            self._report(f'{kind}_open', failure_message(kind, setting, str(error)),
                         key=(dict(SETTINGS)[kind], setting, 'open'))
            return
        self._sinks[kind] = sink
        self._info(f'{sink.parameter}: {"writing" if kind == "file" else "streaming to"} '
                   f'{setting if kind != "spawn" else "a viewer"}')

    def _finalise(self, sink):
        """Flush and disconnect a healthy sink (footer for files), within the timeouts."""
        try:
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
