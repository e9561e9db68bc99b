# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The ROS 2 node ``modal_node``: parameters in, revisions out.

Thin glue around :mod:`planet_gear_ros.core`: every parameter of the active
model's schema is declared with its description, unit, symbol and range
(``startup`` ones read-only); a :class:`~planet_gear_ros.core.revision.Revision`
is computed at startup and after every accepted parameter request, and
published (reliable, transient local, depth 1) on

* ``eigenfrequencies`` — ``std_msgs/Float64MultiArray``, Hz ascending, one
  dimension ``frequency_hz``;
* ``mode_shapes`` — ``std_msgs/Float64MultiArray``, the mass-normalised
  modes Φ as a row-major (dof, mode) array: ``data[i * n + j]`` = Φ[i, j],
  DOF order of the formulation's labels;
* ``critical_speeds`` — ``std_msgs/Float64MultiArray``, one row per
  critical speed (:func:`~planet_gear_ros.ros.messages.critical_speeds_message`);
* ``frequency_sensitivities`` — ``std_msgs/Float64MultiArray``, ∂f/∂p of the
  spectrum at rest, dimensions ``mode`` and ``parameter`` (columns: the
  read-only ``sensitivity_parameters``), once per re-solved spectrum.

The driven member's speed (``input_speed``, ``joint_states``) is answered
with the resonance status on ``/diagnostics``
(:class:`~planet_gear_ros.ros.operation.OperationMonitor`); measured
frequencies (``measured_frequencies``) with a fit of ``fit_parameters`` on
``fit_result`` (:class:`~planet_gear_ros.ros.calibration.Calibration`). Simulated
responses and the Campbell diagram go to Rerun through
:class:`~planet_gear_ros.rerun_output.RerunOutput`, which works in its own
thread so that a slow or absent viewer never delays ROS. Any peer on the
domain can set parameters: the recording path and viewer url are checked
by :class:`~planet_gear_ros.recording_policy.RecordingPolicy` first,
against read-only startup parameters (README, Security).
"""

import dataclasses
import sys

from planet_gear_ros.core.forced.operating import forced_operation
from planet_gear_ros.core.parameters import (complete_coupled, is_ros_node_parameter,
                                             Parameters, specs_of, unknown_rule)
from planet_gear_ros.core.params_file import (load_ros_yaml, read_params_file,
                                              unmatched_file_warning)
from planet_gear_ros.core.revision import compute_revision, needs_revision
from planet_gear_ros.core.schema import ParameterError
from planet_gear_ros.core.spectrum import UnstableError
from planet_gear_ros.recording_policy import RecordingPolicy
from planet_gear_ros.rerun_output import FileRules, RerunOutput
from planet_gear_ros.ros.calibration import Calibration
from planet_gear_ros.ros.forced import LiveSpectrum
from planet_gear_ros.ros.messages import (create_output_publisher, frequencies_message,
                                          modes_message, sensitivities_message)
from planet_gear_ros.ros.operation import OperationMonitor
from planet_gear_ros.ros.parameters import (descriptor, from_ros, params_files,
                                            ros_argument_values, ROS_TYPES, sources_message,
                                            to_ros)
from rcl_interfaces.msg import SetParametersResult
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import Float64MultiArray

NODE_NAME = 'modal_node'
SHUTDOWN_POLL_S = 0.25


class StartupError(Exception):
    """Parameters given at startup that the node cannot run with."""


@dataclasses.dataclass
class _Request:
    """
    What one parameter request carries from the pre-set to the post-set callback.

    rclpy applies a request's parameters one at a time, each through the
    three callbacks; refusals found while converting must reach the on-set
    callback, and the accepted revision the post-set callback.
    """

    refusals: list = dataclasses.field(default_factory=list)
    notes: list = dataclasses.field(default_factory=list)
    candidate: object = None


class ModalNode(Node):
    """
    Publish a revision of the gearbox; compute a new one on every accepted change.

    Attributes
    ----------
    current : Revision
        The last accepted revision, the one last published. A request that
        changes only Rerun sinks (or ROS's own parameters) updates its
        output settings and publishes nothing.
    publications : int
        Revisions published.
    published : int
        Number of the revision published last (-1 before the first).

    """

    def __init__(self, files=(), command_line=()):
        super().__init__(NODE_NAME)
        self._files = ', '.join(files) or 'the command line'
        from_files = self._read_files(files)
        parameters = self._declare()
        # Security: where recordings go, which viewers may be streamed to.
        self._policy = RecordingPolicy.from_parameters(parameters)
        try:
            self._policy.check(parameters.as_dict())
        except ParameterError as error:
            raise StartupError(f'{error} (from {self._files})')
        try:
            self.current = compute_revision(parameters)
        except (ParameterError, UnstableError) as error:
            raise StartupError(f'startup parameters from {self._files}: {error}')
        self.publications = 0
        self.published = -1
        self._request = _Request()
        self._pending = None
        self.get_logger().info(sources_message(from_files, command_line))
        self._frequencies = create_output_publisher(self, Float64MultiArray, 'eigenfrequencies')
        self._modes = create_output_publisher(self, Float64MultiArray, 'mode_shapes')
        self._sensitivities = create_output_publisher(self, Float64MultiArray,
                                                      'frequency_sensitivities')
        self._published_table = None
        self._rerun = RerunOutput(warn=self.get_logger().warning,
                                  info=self.get_logger().info, files=FileRules(
                                      self._policy.directory, self._policy.overwrite,
                                      parameters.rerun_recording_max_mb * 1e6,
                                      parameters.rerun_recording_dir_max_mb * 1e6))
        self._live_spectrum = LiveSpectrum(self._frequencies, self._modes)
        self._operation = OperationMonitor(self, submit_point=self._rerun.submit_point,
                                           follow_speed=self._live_spectrum.sample)
        self._calibration = Calibration(self, submit_log=self._rerun.submit_log)
        # One publication per accepted request: the set_parameters service
        # applies a request's parameters one by one, each with its own
        # post-set call; the guard condition runs once after the request.
        self._changed = self.create_guard_condition(self._publish)
        self.add_pre_set_parameters_callback(self._convert)
        self.add_on_set_parameters_callback(self._validate)
        self.add_post_set_parameters_callback(self._accept)
        self._pending = self.current
        self._publish()

    @property
    def parameters(self):
        """Return the accepted parameter set."""
        return self.current.parameters

    def _read_files(self, files):
        """Check each params file against this node's name; return what each sets."""
        name = self.get_fully_qualified_name()
        from_files = []
        for path in files:
            try:
                warning = unmatched_file_warning(path, read_params_file(path), name)
                names = sorted(load_ros_yaml(path, name))
            except ParameterError as error:
                raise StartupError(str(error))
            if warning:
                self.get_logger().warning(warning)
            from_files.append((path, names))
        return from_files

    def _declare(self):
        # rclpy has no public view of the merged --params-file/-p overrides;
        # they are needed to reject unknown names and to convert types.
        overrides = getattr(self, '_parameter_overrides', None)
        if overrides is None:
            raise StartupError('this rclpy does not expose the parameter overrides '
                               '(Node._parameter_overrides); cannot check them')
        model = overrides.get('model')
        model = (model.value if model is not None and model.type_ == Parameter.Type.STRING
                 else Parameters().model)
        try:
            self._specs = specs_of(model)
        except ParameterError as error:
            raise StartupError(f'{error} (from {self._files})')
        for name in overrides:
            if name not in self._specs and not is_ros_node_parameter(name):
                raise StartupError(f'{name}: {unknown_rule(model)} (from {self._files})')
        values = {}
        for spec in self._specs.values():
            override = overrides.get(spec.name)
            value = spec.default
            if override is not None and override.type_ != Parameter.Type.NOT_SET:
                try:
                    value = from_ros(spec, override)
                except ParameterError as error:
                    raise StartupError(f'{error} (from {self._files})')
            values[spec.name] = value
            if spec.kind.endswith('_array') and not value:
                # An empty list has no element type in rclpy: declare the type.
                self.declare_parameter(spec.name, ROS_TYPES[spec.kind],
                                       descriptor(spec), ignore_override=True)
                self.set_parameters([to_ros(spec, value)])
            else:
                self.declare_parameter(spec.name, to_ros(spec, value).value, descriptor(spec),
                                       ignore_override=True)
        try:
            return Parameters.from_mapping(values)
        except ParameterError as error:
            raise StartupError(f'{error} (from {self._files})')

    def _convert(self, changes):
        """Pre-set: type every value or remember why not; add coupled changes."""
        request = self._request = _Request()
        converted, values = [], {}
        for parameter in changes:
            spec = self._specs.get(parameter.name)
            if spec is None:
                if self.has_parameter(parameter.name):
                    converted.append(parameter)
                    continue
                # rclpy refuses an undeclared name without naming it (its
                # list of names is an exhausted generator): a declared
                # stand-in carries the refusal to _validate.
                request.refusals.append(f'{parameter.name}: {unknown_rule(self.parameters.model)}')
                spec = next(iter(self._specs.values()))
                converted.append(to_ros(spec, getattr(self.parameters, spec.name)))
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
        return converted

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
            if needs_revision(self._specs[n].group for n in names if n in self._specs):
                revision = compute_revision(candidate, self.published + 1, self.current)
            else:
                revision = self.current.with_outputs(candidate)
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
        self._changed.trigger()

    def _publish(self):
        revision, self._pending = self._pending, None
        if revision is None:
            return
        try:
            # A request that changed only the sinks keeps the revision (and a
            # request that mixes sink and model changes gets a new one).
            if revision.number != self.published:
                self._publish_revision(revision)
            else:
                # Same revision: only the sinks change, and a newly opened
                # one gets the current revision.
                self._rerun.submit(revision.number, self._policy.for_sink(revision.parameters),
                                   revision.spectrum, reconfigure=True, plan=revision.response,
                                   operation=revision.operation,
                                   sensitivities=revision.sensitivities)
        except Exception as error:  # noqa: B902 - an exception here would kill the node
            self.get_logger().error(f'publishing revision {revision.number} failed: '
                                    f'{type(error).__name__}: {error}')

    def _publish_revision(self, revision):
        p, spectrum = revision.parameters, revision.spectrum
        # At a carrier speed other than 0 the published spectrum is the one at speed.
        published = revision.at_speed or spectrum
        for warning in revision.warnings + revision.response_notes:
            self.get_logger().warning(warning)
        self._frequencies.publish(frequencies_message(published))
        self._modes.publish(modes_message(published))
        # A revision that kept the spectrum keeps its table: published once.
        if revision.sensitivities is not self._published_table:
            self._sensitivities.publish(sensitivities_message(revision.sensitivities))
            self._published_table = revision.sensitivities
        self.publications += 1
        self.published = revision.number
        self._rerun.submit(revision.number, self._policy.for_sink(p), spectrum,
                           plan=revision.response, operation=revision.operation,
                           sensitivities=revision.sensitivities)
        # After the answer: the run-up of the revision, read per speed sample.
        forced = forced_operation(revision, self.get_logger().warning)
        self._live_spectrum.revision(revision)
        self._operation.publish_revision(revision, forced)
        # Last: the line says the revision reached every output (a shutdown
        # right after it still records it).
        self.get_logger().info(f'revision {revision.number}: spectrum of the '
                               f'{p.planet_count}-planet gearbox\n{published.table()}')

    def destroy_node(self):
        """Destroy the node, then finalise the Rerun recordings."""
        # After a signal the context is gone; destroying first detaches the
        # logger from /rosout, so the closing messages go to the console only.
        self._calibration.close()
        destroyed = super().destroy_node()
        self._rerun.close()
        return destroyed


def _wake():
    """Do nothing: the timer's wake-up is what counts (see :func:`main`)."""


def main(args=None):
    """Run ``modal_node`` until Ctrl-C or SIGTERM; return the exit status."""
    argv = sys.argv if args is None else args
    files = params_files(argv)
    command_line = [value.partition(':=')[0]
                    for value in ros_argument_values(argv, '-p', '--param')]
    try:
        # Before rcl reads them: one clear line instead of rcl's parse error.
        for path in files:
            read_params_file(path)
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
        # down. A timer wakes the wait every 0.25 s, so ok() is checked at
        # least that often. (Not spin_once(timeout_sec=...): rclpy creates
        # and destroys an rcl timer for every such wait, a tenth of its own
        # cost per message under a 1 kHz speed stream.)
        node.create_timer(SHUTDOWN_POLL_S, _wake)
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
