# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Command line without ROS: ``python -m planet_gear_ros COMMAND``.

Commands
--------
spectrum
    Print the spectrum as a table, or as JSON with ``--json``; at the
    ``carrier_speed`` of a model that has one, when it is not 0, the
    spectrum at that speed (frequencies |Im λ| / 2π), its rigid motions
    constrained out (class ``rigid``, JSON ``rigid_modes_removed``);
    ``--unconstrained``: the papers' equation as printed, rigid motions kept
    (each a real, divergent pair λ = ±a at 0 Hz).
config
    Print the parameters as a ROS params file (config/gearbox.yaml), or with
    ``--markdown`` the schema as the table of doc/reference/parameters.md.
record
    Write the Rerun recording the node would stream, without ROS; warnings
    about the response (aliasing) go to stderr.
campbell
    Print the critical speeds (``--json``: the Campbell data), write the
    Campbell diagram to Rerun (``--out``), or print the resonance status at
    one input speed (``--speed RPM``), as /diagnostics would say it.
sensitivity
    Print the exact ∂f/∂p of every mode for every continuous gearbox
    parameter (``--normalised``: (p/f) ∂f/∂p; ``--json``, ``--csv``).
fit
    Fit ``--free`` parameters to ``--measured`` frequencies; ``--out``
    writes the fitted parameters as a params file the node accepts.
sweep
    Natural frequencies of a grid (or ``--random`` set) of designs, streamed
    to CSV (``--out``) and optionally plotted in Rerun (``--rerun``).
response
    The steady state driven by the meshes' transmission error at one speed
    (``--speed RPM``): driven clusters, mesh forces, dynamic factor.
runup
    Resonance peaks of the mesh forces over the speed range with their
    amplification factors; ``--out`` writes the order curves as CSV.
identify
    Resonances (natural frequency, damping ratio, uncertainty) identified
    from a measured run-up: ``--vibration FILE --speed FILE`` or ``--bag``.
sensor
    The predicted line spectrum of a transducer on the held member at one
    speed (``--speed RPM``); ``--out`` a Rerun recording, ``--wav`` a WAV file.

Invalid input exits with status 2 and one line naming the parameter and the
rule it broke. So does a ``campbell`` range that reaches a speed where the
model is unstable: what was computed below that speed is printed first.

"""

import argparse
import json
import os
import sys

from planet_gear_ros import cli_design, cli_forced, cli_measured, cli_sensor
from planet_gear_ros.core.forced.operating import forced_operation
from planet_gear_ros.core.modal.at_speed import (carrier_speed, spectrum_at_speed,
                                                 unconstrained_frequencies)
from planet_gear_ros.core.modal.spectrum import modal_analysis, UnstableError
from planet_gear_ros.core.operation.diagnostics import (critical_speed_table, LEVEL_NAMES,
                                                        resonance_status)
from planet_gear_ros.core.operation.resonance import OK, SpeedError
from planet_gear_ros.core.parameters import Parameters, specs_of
from planet_gear_ros.core.params_file import (load_ros_yaml, parse_text, read_params_file,
                                              to_markdown_table, to_ros_yaml,
                                              unmatched_file_warning)
from planet_gear_ros.core.revision import compute_revision
from planet_gear_ros.core.schema import ParameterError
from planet_gear_ros.core.units import RPM_PER_RAD_S

#: The node whose parameters and status the CLI reproduces (rcl's section rules,
#: the default hardware_id).
NODE = '/modal_node'


def parameters_from_arguments(arguments):
    """Defaults, overridden by ``--params`` FILE, then by each ``--set``."""
    values = {}
    if arguments.params:
        # Read as the node /modal_node would be: rcl's section rules.
        warning = unmatched_file_warning(arguments.params, read_params_file(arguments.params),
                                         NODE)
        if warning:
            print(f'warning: {warning}', file=sys.stderr)
        values = load_ros_yaml(arguments.params, NODE)
    assignments = []
    for assignment in arguments.set:
        name, separator, text = assignment.partition('=')
        if not separator:
            raise ParameterError('--set', 'takes NAME=VALUE', assignment)
        assignments.append((name, text))
    # The model decides which names exist: read it first.
    for name, text in assignments:
        if name == 'model':
            values['model'] = text
    specs = specs_of(values.get('model', Parameters().model))
    for name, text in assignments:
        if name not in specs:
            raise ParameterError(name, 'is not a parameter of planet_gear_ros')
        values[name] = parse_text(specs[name], text)
    return Parameters.from_mapping(values)


def _parser():
    parser = argparse.ArgumentParser(prog='python -m planet_gear_ros',
                                     description=__doc__.split('\n')[0])
    commands = parser.add_subparsers(dest='command', required=True)
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument('--params', metavar='FILE',
                        help='ROS params file, e.g. config/gearbox.yaml')
    common.add_argument('--set', metavar='NAME=VALUE', action='append', default=[],
                        help='override one parameter (repeatable)')
    show = commands.add_parser('spectrum', parents=[common], help='print the spectrum')
    show.add_argument('--json', action='store_true', help='print JSON instead of a table')
    show.add_argument('--unconstrained', action='store_true',
                      help="at a carrier speed: the papers' equation, rigid motions not "
                      'constrained out')
    config = commands.add_parser('config', parents=[common],
                                 help='print the parameters as a ROS params file')
    config.add_argument('--markdown', action='store_true',
                        help='print the schema as a markdown table instead')
    record = commands.add_parser('record', parents=[common],
                                 help='write a Rerun recording without ROS')
    record.add_argument('--out', metavar='FILE.rrd', required=True)
    campbell = commands.add_parser('campbell', parents=[common],
                                   help='critical speeds, Campbell diagram, margin at a speed')
    campbell.add_argument('--json', action='store_true',
                          help='print JSON (the Campbell data, or the status) instead')
    campbell.add_argument('--out', metavar='FILE.rrd',
                          help='write the Campbell diagram as a Rerun recording')
    campbell.add_argument('--speed', metavar='RPM',
                          help="print the resonance status at this speed of the driven member")
    cli_design.add_commands(commands, common)
    cli_forced.add_commands(commands, common)
    cli_measured.add_commands(commands, common)
    cli_sensor.add_commands(commands, common)
    return parser


def _speed_rad_s(text, operation):
    """Parse ``--speed`` (rpm) to rad/s, checked as a speed sample is."""
    try:
        rpm = float(text)
    except ValueError:
        raise ParameterError('--speed', 'must be a number of rpm', text)
    speed = rpm / RPM_PER_RAD_S
    try:
        return operation.margins.margin(speed, source='--speed')
    except SpeedError as error:
        raise ParameterError('--speed', f'{error.rule} (got {rpm:g} rpm = {speed:g} rad/s)')


def _campbell(parameters, arguments):
    revision = compute_revision(parameters)
    operation = revision.operation
    for warning in revision.warnings:
        print(f'warning: {warning}', file=sys.stderr)
    if arguments.out:
        from planet_gear_ros.rerun_output.campbell import record_campbell
        forced = forced_operation(revision, lambda text: print(f'warning: {text}',
                                                               file=sys.stderr))
        record_campbell(operation, arguments.out,
                        None if forced is None else forced.critical_amplitudes(),
                        parameters=parameters)
    if arguments.speed is not None:
        margin = _speed_rad_s(arguments.speed, operation)
        forced = forced_operation(revision, lambda text: print(f'warning: {text}',
                                                               file=sys.stderr))
        if forced is not None:
            margin = forced.classed(margin, OK)
        status = resonance_status(margin, hardware_id=parameters.diagnostic_hardware_id or NODE)
        if forced is not None:
            status = forced.annotate(status, margin)
        if arguments.json:
            print(json.dumps({'level': status.level, 'level_name': LEVEL_NAMES[status.level],
                              'name': status.name, 'message': status.message,
                              'hardware_id': status.hardware_id,
                              'values': dict(status.values)}, indent=2))
        else:
            print(f'{LEVEL_NAMES[status.level]}: {status.message}')
            print(f'  hardware_id: {status.hardware_id}')
            for key, value in status.values:
                print(f'  {key}: {value}')
    elif arguments.json:
        print(json.dumps(operation.campbell.to_dict(), indent=2))
    else:
        g, records = operation.gearing, operation.critical_speeds
        excited = sum(not r.suppressed for r in records)
        phased = sum(r.reason == 'phasing' for r in records)
        top = operation.margins.max_speed * RPM_PER_RAD_S
        print(f'{g.driven} driven, {g.held} held: mesh frequency f_m = '
              f'{g.mesh_hz_per_rad_s:.6g} Hz per rad/s ({g.mesh_hz_per_rad_s / RPM_PER_RAD_S:.6g}'
              f' Hz per rpm); harmonics 1..{parameters.mesh_harmonics}; {len(records)} '
              f'critical speeds in [0, {top:.0f}] rpm, {excited} excited (driven by the meshes), '
              f'{len(records) - excited} not: {phased} by phasing, '
              f'{len(records) - excited - phased} by the mesh geometry')
        print(critical_speed_table(records, operation.stability_limit))
    if operation.stability_limit is not None:
        limit = operation.stability_limit
        raise ParameterError('max_input_speed', 'must stay below the first unstable speed, '
                             f'{limit.speed:.6g} rad/s ({limit.speed * RPM_PER_RAD_S:.6g} rpm)'
                             f': {limit.message}', parameters.max_input_speed)


def _unconstrained(parameters, as_json):
    """Print the papers' spectrum at speed, rigid motions kept (``spectrum --unconstrained``)."""
    speed = carrier_speed(parameters)
    frequencies, rates = unconstrained_frequencies(parameters)
    if as_json:
        print(json.dumps({'carrier_speed': speed, 'frequencies_hz': frequencies.tolist(),
                          'real_eigenvalues': rates.tolist(), 'rigid_modes_removed': 0},
                         indent=2))
        return
    print(f'# at carrier speed {speed:g} rad/s ({speed * RPM_PER_RAD_S:.6g} rpm), the papers\' '
          'equation unconstrained; real pairs lambda = +-'
          f'{", ".join(f"{a:.6g}" for a in rates) or "none"} 1/s (rigid motions, 0 Hz)')
    print(f'{"#":>3}  {"frequency / Hz":>14}')
    for number, frequency in enumerate(frequencies, 1):
        print(f'{number:>3}  {frequency:>14.2f}')


def main(argv=None):
    """Run the command line; return the exit status."""
    parser = _parser()
    arguments = parser.parse_args(argv)
    try:
        parameters = parameters_from_arguments(arguments)
        if arguments.command == 'config':
            sys.stdout.write(to_markdown_table(parameters.model) if arguments.markdown
                             else to_ros_yaml(parameters))
        elif arguments.command == 'record':
            from planet_gear_ros.rerun_output import record_file
            for warning in record_file(parameters, arguments.out):
                print(f'warning: {warning}', file=sys.stderr)
        elif arguments.command == 'campbell':
            _campbell(parameters, arguments)
        elif arguments.command in cli_design.COMMANDS:
            cli_design.COMMANDS[arguments.command](parameters, arguments)
        elif arguments.command in cli_forced.COMMANDS:
            cli_forced.COMMANDS[arguments.command](parameters, arguments)
        elif arguments.command in cli_measured.COMMANDS:
            cli_measured.COMMANDS[arguments.command](parameters, arguments)
        elif arguments.command in cli_sensor.COMMANDS:
            cli_sensor.COMMANDS[arguments.command](parameters, arguments)
        elif arguments.unconstrained and carrier_speed(parameters) != 0.0:
            _unconstrained(parameters, arguments.json)
        else:
            speed = carrier_speed(parameters)
            result = (spectrum_at_speed(parameters) if speed != 0.0
                      else modal_analysis(parameters))
            if arguments.json:
                print(json.dumps(result.to_dict(), indent=2))
            else:
                if speed != 0.0:
                    print(f'# at carrier speed {speed:g} rad/s ({speed * RPM_PER_RAD_S:.6g} rpm), '
                          'frequencies |Im lambda| / 2 pi')
                print(result.table())
    except (ParameterError, UnstableError) as error:
        print(f'error: {error}', file=sys.stderr)
        return 2
    except BrokenPipeError:
        # The reader went away (``... --out - | head``): stop quietly, as cat does.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    return 0
