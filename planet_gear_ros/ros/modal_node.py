# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The ROS 2 node ``modal_node``: parameters in, revisions out.

Every parameter of the model's schema is declared (``startup`` ones
read-only); a :class:`~planet_gear_ros.core.revision.Revision` is computed
at startup and after every accepted request. The request is answered after
the part that can refuse it (``solve_revision``), the frequencies and modes
go out at once, the rest (``complete_revision``, Rerun) once no request has
come for ANALYSIS_DELAY_S (at the latest ANALYSIS_MAX_DELAY_S after the
first revision waiting), then the run-up in the forced worker's thread, then
``critical_speeds``, ``/diagnostics`` and the log line in revision order
(``ros/ordered``). Topic layouts: doc/reference/topics.md. The live inputs
each have their module (``ros/operation``, ``ros/calibration``,
``ros/sensor``, ``ros/vibration``); Rerun output has its own thread. Any
peer on the domain can set parameters: ``recording_policy`` checks the
recording path and viewer url first (doc/how-to/security.md).
"""

import collections
import dataclasses
import sys
import time

from planet_gear_ros.core.modal.spectrum import UnstableError
from planet_gear_ros.core.parameters import complete_coupled, unknown_rule
from planet_gear_ros.core.params_file import read_params_file
from planet_gear_ros.core.revision import complete_revision, needs_revision, solve_revision
from planet_gear_ros.core.schema import ParameterError
from planet_gear_ros.recording_policy import needs_response, RecordingPolicy
from planet_gear_ros.ros.messages import (create_output_publisher, drop_default_event_handlers,
                                          frequencies_message, modes_message,
                                          sensitivities_message)
from planet_gear_ros.ros.hand_back import HandBack
from planet_gear_ros.ros.ordered import InOrder
from planet_gear_ros.ros.parameters import (declare_schema, from_ros, params_files,
                                            read_startup_files, ros_argument_values,
                                            sources_message, StartupError, to_ros)
from planet_gear_ros.ros.requests import (answer_set_parameters, entry_count_refusal,
                                          replace_set_parameters_service, RequestState,
                                          unchanged_read_only)
from planet_gear_ros.ros.revision_log import revision_line, superseded_line, WarningOnce
from rcl_interfaces.msg import SetParametersResult
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.logging import LoggingSeverity
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

NODE_NAME = 'modal_node'
ANALYSIS_DELAY_S = 0.05
ANALYSIS_MAX_DELAY_S = 0.5


class ModalNode(Node):
    """
    Publish a revision of the gearbox; compute a new one on every accepted change.

    Attributes
    ----------
    current : Revision
        The last accepted revision, the one last published. A request that
        changes only Rerun sinks (or ROS's own parameters) updates its
        output settings and publishes nothing. Its ``operation`` and
        ``sensitivities`` are None until it is complete.
    publications : int
        Revisions published.
    published : int
        Number of the revision published last (-1 before the first).

    """

    def __init__(self, files=(), command_line=()):
        super().__init__(NODE_NAME)
        drop_default_event_handlers(self)
        # At once, before discovery can announce rclpy's own service to a
        # client that would then send to a server about to go.
        replace_set_parameters_service(
            self, lambda request, response: answer_set_parameters(self, request, response))
        self._files = ', '.join(files) or 'the command line'
        from_files = read_startup_files(self, files)
        self._specs, parameters = declare_schema(self, self._files)
        # Security: where recordings go, which viewers may be streamed to.
        self._policy = RecordingPolicy.from_parameters(parameters)
        try:
            self._policy.check(parameters.as_dict())
        except ParameterError as error:
            raise StartupError(f'{error} (from {self._files})')
        try:
            self.current = solve_revision(parameters,
                                          simulated=needs_response(parameters))
        except (ParameterError, UnstableError) as error:
            raise StartupError(f'startup parameters from {self._files}: {error}')
        self.publications = 0
        self.published = -1
        self._request = RequestState()
        self._pending = None
        self._unanalysed = None      # published, its analysis not yet published
        self._completed = None       # the last complete revision
        self._waiting_since = None   # monotonic s: the first revision waiting for analysis
        self._logged_parameters = None
        self._warnings = WarningOnce(self.get_logger().warning)
        self._frequencies = create_output_publisher(self, Float64MultiArray, 'eigenfrequencies')
        self._modes = create_output_publisher(self, Float64MultiArray, 'mode_shapes')
        # One publication per accepted request: the set_parameters service
        # applies a request's parameters one by one, each with its own
        # post-set call; _on_changed runs once after the request.
        self.hand_back = HandBack(self)
        self._forced_results = collections.deque()
        self._in_order = InOrder(self._publish_last)
        # Only while a revision waits: the executor walks every timer per speed message.
        self._completion = None
        # The spectrum first (benchmark 5): what only the rest of the revision
        # or later requests need is set up after it is out; no request is
        # taken before the executor spins.
        self._pending = self.current
        self._publish()
        self.get_logger().info(sources_message(from_files, command_line))
        self._start_outputs(parameters)
        self.add_pre_set_parameters_callback(self._convert)
        self.add_on_set_parameters_callback(self._validate)
        self.add_post_set_parameters_callback(self._accept)
        # The startup revision is complete before any request is taken: a
        # request in the first ANALYSIS_DELAY_S must not leave it unanalysed.
        self._complete()

    def _start_outputs(self, parameters):
        """Create what the rest of a revision and the live inputs publish to."""
        # Imported here, once the startup spectrum is out: the path to it needs
        # none of them (the Rerun, forced-response and sensor modules).
        from planet_gear_ros.rerun_output import FileRules, RerunOutput
        from planet_gear_ros.ros.calibration import Calibration
        from planet_gear_ros.ros.forced import ForcedWorker, LiveSpectrum
        from planet_gear_ros.ros.operation import OperationMonitor
        from planet_gear_ros.ros.sensor import VirtualSensor
        from planet_gear_ros.ros.vibration import fan_out, MeasuredVibration
        self._sensitivities = create_output_publisher(self, Float64MultiArray,
                                                      'frequency_sensitivities')
        self._published_table = None
        self._rerun = RerunOutput(warn=self.get_logger().warning,
                                  info=self.get_logger().info, files=FileRules(
                                      self._policy.directory, self._policy.overwrite,
                                      parameters.rerun_recording_max_mb * 1e6,
                                      parameters.rerun_recording_dir_max_mb * 1e6))
        self._sensor = VirtualSensor(self, submit_log=self._rerun.submit_log)
        self._live_spectrum = LiveSpectrum(self._frequencies, self._modes)
        self._operation = OperationMonitor(self, submit_point=self._rerun.submit_point,
                                           submit_speed=self._submit_speed,
                                           follow_speed=self._live_spectrum.sample)
        self._calibration = Calibration(self, submit_log=self._rerun.submit_log)
        self._vibration = MeasuredVibration(self, self._operation.diagnostics,
                                            self._rerun.submit_log, self._calibration.submit)
        # The run-up of a revision (0.3-0.8 s) in a thread of its own; the rest of
        # the revision's outputs follow it in the executor's thread.
        self._forced_worker = ForcedWorker(self._forced_done, fan_out(
            self._sensor.publish_revision, self._vibration.publish_revision),
            self.get_logger().warning)

    @property
    def parameters(self):
        """Return the accepted parameter set."""
        return self.current.parameters

    def _submit_speed(self, speed, now_s):
        """Hand an accepted speed sample to the virtual and the measured sensor."""
        self._sensor.submit_speed(speed, now_s)
        self._vibration.submit_speed(speed, now_s)

    def _convert(self, changes):
        """Pre-set: type every value or remember why not; add coupled changes."""
        request = self._request = RequestState()
        converted, values = [], {}
        too_many = entry_count_refusal(len(changes))
        if too_many:
            request.refusals.append(too_many)
            return [self._stand_in()]
        kept = [p for p in changes if not unchanged_read_only(self, p, self._is_current)]
        for parameter in kept:
            spec = self._specs.get(parameter.name)
            if spec is None:
                if self.has_parameter(parameter.name):
                    converted.append(parameter)
                    continue
                # rclpy refuses an undeclared name without naming it (its
                # list of names is an exhausted generator): a declared
                # stand-in carries the refusal to _validate.
                request.refusals.append(f'{parameter.name}: {unknown_rule(self.parameters.model)}')
                converted.append(self._stand_in())
                continue
            try:
                values[spec.name] = from_ros(spec, parameter)
                converted.append(to_ros(spec, values[spec.name]))
            except Exception as error:  # noqa: B902 - any bad value is a rejection
                # rclpy rejects a wrong type without naming the parameter;
                # pass the current value through and reject it in _validate.
                request.refusals.append(str(error))
                converted.append(to_ros(spec, getattr(self.parameters, spec.name)))
        if not request.refusals:
            extra, request.notes = complete_coupled(self.parameters, values)
            converted += [to_ros(self._specs[name], value) for name, value in extra.items()]
        # Only unchanged read-only values: rclpy refuses an empty list.
        return converted or [self._stand_in()]

    def _stand_in(self):
        """Return an output setting at its current value: changes nothing, publishes nothing."""
        spec = next(s for s in self._specs.values() if not needs_revision([s.group]))
        return to_ros(spec, getattr(self.parameters, spec.name))

    def _is_current(self, name, parameter):
        spec = self._specs.get(name)
        if spec is None:
            return parameter.value == self.get_parameter(name).value
        return from_ros(spec, parameter) == getattr(self.parameters, name)

    def _validate(self, changes):
        """On-set: accept only values the model can use; compute the revision once."""
        names = [p.name for p in changes]
        request = self._request
        if request.refusals:
            reason, request.refusals = '; '.join(request.refusals), []
            return SetParametersResult(successful=False, reason=reason)
        try:
            values = {p.name: from_ros(self._specs[p.name], p)
                      for p in changes if p.name in self._specs}
            self._policy.check(values, self.parameters)
            candidate = self.parameters.replace(**values)
            # Every request that names a model, response or operation
            # parameter is published, even with unchanged values.
            simulated = needs_response(candidate)
            if needs_revision(self._specs[n].group for n in names if n in self._specs):
                revision = solve_revision(candidate, self.published + 1, self.current,
                                          simulated)
            else:
                revision = self.current.with_outputs(candidate, simulated)
        except ParameterError as error:
            # A change can break a rule of another parameter (planet_count
            # with the response length): name what was changed first.
            reason = str(error) if error.name in names else f'{", ".join(names)}: {error}'
            return SetParametersResult(successful=False, reason=reason)
        except UnstableError as error:
            return SetParametersResult(successful=False,
                                       reason=f'{", ".join(names)}: {error}')
        except Exception as error:  # noqa: B902 - an exception here would kill the node
            return SetParametersResult(successful=False, reason=f'{", ".join(names)}: '
                                       f'internal error {type(error).__name__}: {error}')
        request.candidate = revision
        return SetParametersResult(successful=True)

    def _accept(self, changes):
        """Post-set: the request's values are stored; publish once after it."""
        self.current = self._request.candidate
        # rclpy drops the reason of a successful result: say it in the log.
        for note in self._request.notes:
            self.get_logger().info(note)
        self._pending = self.current
        self.hand_back.call(self._on_changed)

    def _on_changed(self):
        self._publish_forced()
        self._publish()

    def _publish(self):
        revision, self._pending = self._pending, None
        if revision is None:
            return
        try:
            # A request that changed only the sinks keeps the revision (and a
            # request that mixes sink and model changes gets a new one).
            if revision.number != self.published:
                self._publish_frequencies(revision)
            elif revision.operation is not None:
                # Same revision: only the sinks change, and a newly opened
                # one gets the current revision. (Not yet complete: its
                # completion submits it with the sinks then current.)
                self._rerun.submit(revision, reconfigure=True)
        except Exception as error:  # noqa: B902 - an exception here would kill the node
            self.get_logger().error(f'publishing revision {revision.number} failed: '
                                    f'{type(error).__name__}: {error}')

    def _publish_frequencies(self, revision):
        """Publish what the answer computed (frequencies, modes); the rest comes after."""
        # At a carrier speed other than 0 the published spectrum is the one at speed.
        published = revision.at_speed or revision.spectrum
        self._frequencies.publish(frequencies_message(published))
        # The log's own stamp comes after rclpy's caller lookup, 15 ms on a
        # process's first log call: the instant is in the line (benchmark 5).
        instant = time.time()
        self._modes.publish(modes_message(published))
        self.publications += 1
        self.published = revision.number
        self.get_logger().debug(f'revision {revision.number}: frequencies published '
                                f'at {instant:.6f} s')
        superseded, self._unanalysed = self._unanalysed, revision
        if superseded is not None:
            self._in_order.ready(superseded, newer=revision.number)
        self._warnings(revision.warnings + revision.response_notes)
        now = time.monotonic()
        if self._waiting_since is None:
            self._waiting_since = now
        # A quiet spell of ANALYSIS_DELAY_S, bounded: restart the delay only
        # while the first waiting revision is young.
        if self._completion is None:
            self._completion = self.create_timer(ANALYSIS_DELAY_S, self._complete)
        elif now - self._waiting_since < ANALYSIS_MAX_DELAY_S:
            self._completion.reset()

    def _complete(self):
        """Complete the revision published last and publish the rest of it."""
        if self._completion is not None:
            self.destroy_timer(self._completion)
            self._completion = None
        revision, self._unanalysed, self._waiting_since = self._unanalysed, None, None
        if revision is None:
            return
        try:
            revision = complete_revision(revision, self._completed)
        except Exception as error:  # noqa: B902 - an exception here would kill the node
            self.get_logger().error(f'revision {revision.number}: operation analysis failed: '
                                    f'{type(error).__name__}: {error}')
            return
        self._completed = revision
        if self.current.number == revision.number:
            # The current parameters: a sink-only request may have come in between.
            self.current = revision = dataclasses.replace(
                revision, parameters=self.current.parameters, response=self.current.response,
                response_notes=self.current.response_notes)
        try:
            self._publish_analysis(revision)
        except Exception as error:  # noqa: B902 - an exception here would kill the node
            self.get_logger().error(f'publishing revision {revision.number} failed: '
                                    f'{type(error).__name__}: {error}')

    def _publish_analysis(self, revision):
        # A revision that kept the spectrum keeps its table: published once.
        if revision.sensitivities is not self._published_table:
            self._sensitivities.publish(sensitivities_message(revision.sensitivities))
            self._published_table = revision.sensitivities
        self._rerun.submit(revision)
        # After the answer, off the executor: the run-up of the revision, read per
        # speed sample; then _publish_forced.
        self._in_order.waiting(revision)
        self._forced_worker.submit(revision)

    def _forced_done(self, revision, forced):
        """In the forced worker's thread: hand the result to the executor's thread."""
        self._forced_results.append((revision, forced))
        self.hand_back.call(self._on_changed)

    def _publish_forced(self):
        while self._forced_results:
            self._in_order.ready(*self._forced_results.popleft())

    def _publish_last(self, revision, forced, newer):
        try:
            if newer is None:
                self._publish_operation(revision, forced)
            else:
                self.get_logger().info(superseded_line(revision, self._logged_parameters, newer))
                self._logged_parameters = revision.parameters
        except Exception as error:  # noqa: B902 - an exception here would kill the node
            self.get_logger().error(f'publishing revision {revision.number} failed: '
                                    f'{type(error).__name__}: {error}')

    def _publish_operation(self, revision, forced):
        if self.current.number == revision.number:
            # A sink-only request may have come in during the run-up.
            revision = self.current
        p, spectrum = revision.parameters, revision.spectrum
        if forced is not None:
            self._rerun.submit_order_curves(revision.number, forced.run, forced.peaks)
        self._live_spectrum.revision(revision)
        self._operation.publish_revision(revision, forced)
        logger = self.get_logger()
        if logger.get_effective_level() <= LoggingSeverity.DEBUG:
            logger.debug(f'revision {revision.number}: spectrum\n'
                         f'{(revision.at_speed or spectrum).table()}')
        # Last: the line says the revision reached every output (a shutdown
        # right after it still records it).
        logger.info(revision_line(revision, self._logged_parameters, self._operation.margin))
        self._logged_parameters = p

    def destroy_node(self):
        """Destroy the node, then finalise the Rerun recordings."""
        # After a signal the context is gone; destroying first detaches the
        # logger from /rosout, so the closing messages go to the console only.
        self._calibration.close()
        self._forced_worker.close()
        self._sensor.close()
        self._vibration.close()
        destroyed = super().destroy_node()
        self._rerun.close()
        return destroyed


def main(args=None):
    """Run ``modal_node`` until Ctrl-C or SIGTERM; return the exit status."""
    argv = sys.argv if args is None else args
    command_line = [value.partition(':=')[0]
                    for value in ros_argument_values(argv, '-p', '--param')]
    try:
        # Before rcl reads them: one clear line instead of rcl's parse error.
        files = {path: read_params_file(path) for path in params_files(argv)}
    except ParameterError as error:
        print(f'{NODE_NAME}: {error}', file=sys.stderr)
        return 2
    try:
        rclpy.init(args=argv)
    except RuntimeError as error:
        print(f'{NODE_NAME}: cannot start: {str(error).split(", at ")[0]}', file=sys.stderr)
        return 2
    node = None
    try:
        # Created before the node: a signal during start-up shuts the
        # context down, after which no executor could be created.
        executor = SingleThreadedExecutor()
        node = ModalNode(files, command_line)
        executor.add_node(node)
        # Not executor.spin() alone: once in ~10 signalled runs under load
        # its wait was not woken although the signal had shut the context
        # down. The status timer (operation.CHECK_PERIOD_S, 0.1 s) wakes the
        # wait, so ok() is checked at least that often; no timer of its own
        # (the executor walks each per speed message, see hand_back). (Not
        # spin_once(timeout_sec=...): rclpy creates and destroys an rcl timer
        # for every such wait.)
        while rclpy.ok():
            executor.spin_once()
    except StartupError as error:
        print(f'{NODE_NAME}: {error}', file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        # rcl's "context is not valid" after a signal during start-up.
        if rclpy.ok():
            raise
    finally:
        if node is not None:
            node.destroy_node()
        try:
            rclpy.try_shutdown()
        except RuntimeError:
            pass  # the signal handler shut the context down at the same moment
    return 0


if __name__ == '__main__':
    sys.exit(main())
