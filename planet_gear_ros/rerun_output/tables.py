# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The markdown tables of a revision: spectrum, parameters, coordinates; series names.

The classes of the modes are explained where they are shown (table and
series names), by the cyclic wave number k of the planets' motion.
"""

CLASS_MEANING = {
    'rotational': 'planets in phase, wave number k = 0: the central members turn, no centre '
                  'moves',
    'translational': 'wave number k = 1: the central members translate',
    'planet': 'wave number k ≥ 2: the planets alone, the central members stand still',
    'mixed': 'no single wave number (unequally spaced planets)',
}


#: A longer list is cut, so that the unit column stays on screen.
LIST_CHARS = 48


def _md(value):
    return str(value).replace('|', '\\|').replace('\n', ' ')


def _format_value(spec, value):
    if spec.kind == 'float':
        return f'{value:g}'
    if spec.kind == 'float_array':
        return '[' + ', '.join(f'{v:g}' for v in value) + ']' if value else '[] (equally spaced)'
    if spec.kind == 'str':
        return f'`{value}`' if value else '(empty)'
    if spec.kind == 'str_array':
        text = ', '.join(value)
        if len(text) <= LIST_CHARS:
            return f'[{text}]'
        shown = []
        while len(', '.join(shown + [value[len(shown)]])) <= LIST_CHARS - 12:
            shown.append(value[len(shown)])
        return f'[{", ".join(shown)}, … {len(value) - len(shown)} more]'
    return str(value).lower() if isinstance(value, bool) else str(value)


def _class_name(spectrum, i):
    k = int(spectrum.wave_numbers[i])
    return spectrum.classes[i] + (f' (k = {k})' if k >= 0 else '')


def mode_names(spectrum):
    """Series names of the modal coordinates, e.g. ``mode 05: 1779.4 Hz, rotational (k = 0)``."""
    return [f'mode {i + 1:02d}: {f:.1f} Hz, {_class_name(spectrum, i)}'
            for i, f in enumerate(spectrum.frequencies_hz)]


def spectrum_markdown(revision, spectrum):
    """Markdown table of ``spectrum``: index, frequency, multiplicity, class, wave number."""
    lines = [f'### Spectrum (revision {revision})', '',
             '| # | frequency / Hz | multiplicity | class | k |', '|---:|---:|---:|:---|---:|']
    for cluster in spectrum.clusters:
        for i in cluster.indices:
            k = int(spectrum.wave_numbers[i])
            lines.append(f'| {i + 1} | {spectrum.frequencies_hz[i]:.2f} | '
                         f'{cluster.multiplicity} | {spectrum.classes[i]} | '
                         f'{k if k >= 0 else "-"} |')
    lines += ['', 'Classes, by the cyclic wave number k of the planets\' motion:', '']
    lines += [f'* **{name}**: {CLASS_MEANING[name]}' for name in CLASS_MEANING
              if name in spectrum.classes]
    return '\n'.join(lines) + '\n'


def parameters_markdown(revision, parameters, notes=(), effective=None):
    """
    Markdown table of ``parameters``: name, value, unit; then ``notes`` as bullets.

    ``effective`` maps a parameter name to the text shown instead of its
    value (e.g. the sample rate that an automatic 0 stands for).
    """
    effective = effective or {}
    lines = [f'### Parameters (revision {revision})', '', '| name | value | unit |',
             '|:---|---:|:---|']
    for spec in parameters.schema:
        value = effective.get(spec.name,
                              _format_value(spec, getattr(parameters, spec.name)))
        lines.append(f'| {spec.name} | {_md(value)} | {_md(spec.unit)} |')
    if notes:
        lines.append('')
        lines += [f'* {_md(note)}' for note in notes]
    return '\n'.join(lines) + '\n'


def coordinates_markdown(revision, labels, drawing, series):
    """Markdown table of the physical series: label, body, what it measures, unit."""
    owner = {}
    for body in drawing.bodies:
        for attribute, what in (('x', 'x translation'), ('y', 'y translation'),
                                ('rotation', 'rotation')):
            if getattr(body, attribute) is not None:
                owner[getattr(body, attribute)] = (body.name, what)
    lines = [f'### Coordinates (revision {revision})', '',
             'Each series has the colour of its body in the gearbox drawing (a y translation '
             'its darker shade). Ring and planets turn clockwise-positive, the sun '
             'counter-clockwise-positive, as in the model.', '',
             '| series | body | coordinate | unit |', '|:---|:---|:---|:---|']
    for kind, unit in zip(series, ('µm', 'µrad')):
        for i in kind.indices:
            lines.append(f'| {labels[i]} | {owner[i][0]} | {owner[i][1]} | {unit} |')
    return '\n'.join(lines) + '\n'
