# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Sinks and streams of the Rerun output: loading rerun, quarantine, failure messages.

The lowest module of the package that touches ``rerun`` (lazily): the node's
worker (:mod:`.streams`) and the CLI's one-off files (:mod:`.files`,
:mod:`.record`) build on it, and it imports neither.

A sink is one ``RecordingStream`` and what it streams to, set by one
parameter (:data:`~planet_gear_ros.recording_policy.SINK_SETTINGS`); the
helpers here turn rerun's errors into the one-line warnings that name that
parameter.

A recording file is created by :func:`create_recording`, not by rerun: its
name is opened relative to an open handle of the recording directory,
component by component, never following a link (``O_NOFOLLOW``), and created
exclusively (``O_EXCL``), or, when overwriting is allowed, reopened only if
it is a regular Rerun recording with one hard link. rerun then writes to that
very file through ``/proc/self/fd/N``: swapping its name for a link
afterwards changes nothing, and the handle tells the file's size for the
disk bounds (``rerun_recording_max_mb``, ``rerun_recording_dir_max_mb``).

A stream whose sink failed (at open or at a flush) is never flushed
without a timeout, disconnected or dropped again: in rerun 0.41 that hangs
forever after a mid-stream write error, and so does rerun's own exit
handler. Such streams are *quarantined* (:func:`quarantine`): a reference
is leaked on purpose (so that their Rust ``Drop`` never runs, even at
interpreter exit), rerun's atexit shutdown is unregistered, and this
module's own atexit handler closes the registered outputs' healthy streams
instead. The process then exits normally.
"""

import atexit
import ctypes
import errno
import os
import re
import shutil
import stat
import threading
import weakref

from planet_gear_ros.recording_policy import RRD_MAGIC, SINK_SETTINGS

from planet_gear_ros.rerun_output.transport.viewer import (kill_group, SinkError, start_viewer,
                                                           viewer_exit_reason)

APPLICATION_ID = 'planet_gear_ros'
FLUSH_TIMEOUT_S = 10.0
_quarantined = []
_outputs = weakref.WeakSet()
_atexit_registered = False


def load_rerun():
    """Import rerun on first use (≈0.4 s), never at module import."""
    import rerun
    # Registered after rerun's own atexit shutdown, so it runs before it.
    _register_atexit()
    return rerun


def new_stream(rr, recording_id):
    """Return a new RecordingStream of this application for ``recording_id``."""
    return rr.RecordingStream(APPLICATION_ID, recording_id=recording_id)


def quarantine(stream):
    """
    Keep a broken stream alive until the process ends, so that nothing hangs.

    Its Rust ``Drop`` (and rerun's atexit shutdown) would wait forever for a
    sink that no longer accepts data; a leaked reference keeps it from
    running, and this module's atexit handler closes the healthy streams.
    """
    rr = load_rerun()
    ctypes.pythonapi.Py_IncRef(ctypes.py_object(stream))
    _quarantined.append(stream)
    rr.unregister_shutdown()
    _register_atexit()


def register(output):
    """Have ``output.close(timeout_s=5.0)`` called at exit unless ``forget`` came first."""
    _outputs.add(output)


def forget(output):
    """Undo :func:`register` (``output`` closed itself)."""
    _outputs.discard(output)


def _register_atexit():
    global _atexit_registered
    if not _atexit_registered:
        atexit.register(_close_all)
        _atexit_registered = True


def _close_all():
    """Atexit: close every registered output (healthy streams get a footer)."""
    for output in list(_outputs):
        output.close(timeout_s=5.0)


def os_reason(error):
    """Return the OS part of a rerun error, e.g. ``No such file or directory (os error 2)``."""
    text = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
    match = re.search(r'([^:]*\(os error \d+\))', text)
    return match.group(1).strip() if match else text


def stalled_reason(path, error):
    """Explain a file flush that timed out (rerun prints the OS error only to stderr)."""
    try:
        free = shutil.disk_usage(os.path.dirname(os.path.abspath(path))).free
    except OSError:
        free = None
    if free is not None and free < 1 << 20:
        return f'no space left on device ({free} bytes free; {error})'
    return f'writes stalled ({error}; rerun printed the OS error to stderr)'


def disconnect(stream, timeout_s):
    """Disconnect (finalise) ``stream`` in a daemon thread; False if it did not return."""
    worker = threading.Thread(target=stream.disconnect, name='rerun-disconnect', daemon=True)
    worker.start()
    worker.join(max(timeout_s, 0.1))
    return not worker.is_alive()


def write_failure(kind):
    """Failure kind of a sink that stopped taking data (for ``stats['failures']``)."""
    return 'file_write' if kind == 'file' else f'{kind}_stream'


def failure_message(kind, setting, reason):
    """Return the one-line warning of a failed sink, naming its parameter."""
    name = dict(SINK_SETTINGS)[kind]
    if kind == 'file':
        return (f'{name}: cannot write {setting}: {reason}; recording disabled until {name} '
                'changes')
    if kind == 'url':
        return (f'{name}: cannot stream to {setting}: {reason}; streaming disabled until '
                f'{name} changes')
    return (f'{name}: viewer failed: {reason}; disabled until {name} is set to false and '
            'back to true')


_DIRECTORY_FLAGS = os.O_RDONLY | os.O_DIRECTORY | os.O_CLOEXEC
_FILE_FLAGS = os.O_NOFOLLOW | os.O_CLOEXEC | os.O_NONBLOCK
# Files of the recording directory counted for its bound (a bounded scan).
_SCAN_LIMIT = 10000


def create_recording(path, directory, overwrite=False):
    """
    Return a write handle of the recording file ``path`` inside ``directory``, links unfollowed.

    ``path`` is created (``O_EXCL``); if it exists and ``overwrite`` is true
    it is reopened and emptied only if it is a regular file with one hard
    link that starts with :data:`RRD_MAGIC`.

    Raises
    ------
    OSError
        ``ELOOP`` for a link anywhere below ``directory``, ``EEXIST`` for an
        existing file that may not be overwritten, ``EXDEV`` for a path
        outside ``directory``, or what the OS said.

    """
    parts = os.path.relpath(path, directory).split(os.sep)
    if '..' in parts or os.path.isabs(parts[0]):
        raise OSError(errno.EXDEV, 'outside the recording directory')
    folder = os.open(directory, _DIRECTORY_FLAGS)
    try:
        for part in parts[:-1]:
            inner = os.open(part, _DIRECTORY_FLAGS | os.O_NOFOLLOW, dir_fd=folder)
            os.close(folder)
            folder = inner
        try:
            return os.open(parts[-1], os.O_WRONLY | os.O_CREAT | os.O_EXCL | _FILE_FLAGS, 0o644,
                           dir_fd=folder)
        except FileExistsError:
            if not overwrite:
                raise
        handle = os.open(parts[-1], os.O_RDWR | _FILE_FLAGS, dir_fd=folder)
        status = os.fstat(handle)
        problem = ('exists and is not a regular file' if not stat.S_ISREG(status.st_mode) else
                   'exists with more than one hard link' if status.st_nlink != 1 else
                   'exists and is not a Rerun recording'
                   if os.pread(handle, len(RRD_MAGIC), 0) != RRD_MAGIC else None)
        if problem:
            os.close(handle)
            raise OSError(errno.EEXIST, problem)
        os.ftruncate(handle, 0)
        return handle
    finally:
        os.close(folder)


def directory_bytes(directory):
    """Return the bytes held by the regular files directly in ``directory`` (a bounded scan)."""
    total = 0
    try:
        with os.scandir(directory) as entries:
            for count, entry in enumerate(entries):
                if count >= _SCAN_LIMIT:
                    break
                if entry.is_file(follow_symlinks=False):
                    total += entry.stat(follow_symlinks=False).st_size
    except OSError:
        pass
    return total


class Sink:
    """One RecordingStream and what it streams to; ``handle`` is a file's own descriptor."""

    def __init__(self, kind, setting, stream, viewer=None, viewer_log=None, handle=None,
                 budget=None):
        self.kind = kind
        self.handle = handle
        self.budget = budget                    # bytes the file may grow to
        self.parameter = dict(SINK_SETTINGS)[kind]
        self.setting = setting
        self.stream = stream
        self.viewer = viewer
        self.viewer_log = viewer_log
        self.revisions = 0                      # revision headers logged to it
        self.planets = 0                        # highest planet number drawn so far
        self.modes = None                       # newest revision's mode shapes drawn (files)
        self.layout = None                      # what its blueprint was made of
        self.latest_layout = None               # what its last revision's would be (files)

    def size(self):
        """Return the bytes written to the file so far (0 for other sinks)."""
        return os.fstat(self.handle).st_size if self.handle is not None else 0

    def over_budget(self):
        """Return True for a file that has reached its bytes budget."""
        return self.budget is not None and self.size() >= self.budget

    def release(self):
        """Close the file's own descriptor (rerun holds its own)."""
        if self.handle is not None:
            os.close(self.handle)
            self.handle = None


def open_sink(rr, kind, setting, blueprint, recording_id, files=None):
    """
    Open the sink ``kind`` at ``setting`` with the default ``blueprint``.

    ``files`` is a :class:`FileRules` (directory, overwrite, bytes bounds);
    None: the directory of ``setting``, an existing recording overwritten
    (the caller checked the name), no bounds.

    Returns
    -------
    Sink

    Raises
    ------
    SinkError
        With the reason (the OS's, for a file); the stream is quarantined
        and a started viewer killed.

    """
    handle = budget = None
    if kind == 'file':
        files = files or FileRules(os.path.dirname(os.path.abspath(setting)), overwrite=True)
        budget = files.budget(setting)
        if budget <= 0:
            raise SinkError(f'rerun_recording_dir {files.directory} holds the most bytes '
                            f'rerun_recording_dir_max_mb allows ({files.directory_limit:.0f})')
        try:
            handle = create_recording(setting, files.directory, files.overwrite)
        except OSError as error:
            raise SinkError(f'{error.strerror} (os error {error.errno})') from None
    stream = new_stream(rr, recording_id)
    viewer = viewer_log = None
    try:
        if kind == 'file':
            # rerun opens the very file created above, whatever its name is now.
            stream.save(f'/proc/self/fd/{handle}', default_blueprint=blueprint)
        elif kind == 'url':
            stream.connect_grpc(setting, default_blueprint=blueprint)
        else:
            viewer, url, viewer_log = start_viewer()
            stream.connect_grpc(url, default_blueprint=blueprint)
            # The viewer listens before it opens its window; without a
            # usable display it exits right after.
            if viewer.poll() is not None:
                raise SinkError(viewer_exit_reason(viewer, viewer_log))
    except (RuntimeError, ValueError, OSError, SinkError) as error:
        reason = os_reason(error) if kind == 'file' else str(error).splitlines()[0]
        # Never dropped: a stream whose sink broke may hang in its Drop.
        quarantine(stream)
        kill_group(viewer)
        if handle is not None:
            os.close(handle)
        raise SinkError(reason) from None
    return Sink(kind, setting, stream, viewer, viewer_log, handle, budget)


class FileRules:
    """
    Where recording files may be created and how large they may grow.

    Parameters
    ----------
    directory : str
        The recording directory (``rerun_recording_dir``).
    overwrite : bool
        ``rerun_recording_overwrite``.
    file_limit, directory_limit : float
        Bytes one file, and all files directly in ``directory``, may hold
        (``rerun_recording_max_mb``, ``rerun_recording_dir_max_mb``); inf: no bound.

    """

    def __init__(self, directory, overwrite=False, file_limit=float('inf'),
                 directory_limit=float('inf')):
        self.directory = directory
        self.overwrite = overwrite
        self.file_limit = file_limit
        self.directory_limit = directory_limit

    def budget(self, path):
        """Return the bytes a new recording at ``path`` may grow to."""
        used = directory_bytes(self.directory) if self.directory_limit < float('inf') else 0
        try:
            # An overwritten file gives its bytes back.
            if os.path.dirname(os.path.abspath(path)) == os.path.abspath(self.directory):
                used -= os.lstat(path).st_size
        except OSError:
            pass
        return min(self.file_limit, self.directory_limit - used)
