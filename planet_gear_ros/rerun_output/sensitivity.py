# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The frequency sensitivities of a revision in Rerun: a heat map and its legend.

Rerun 0.41's tensor view can neither label its rows and columns nor show a
colour bar, so the view draws the heat map as an image in a 2-D view, with
its row labels (mode and frequency), column numbers and a colour key.

Entity layout (per revision, at ``sim_time`` 0 and on the ``revision``
timeline, like the spectrum of :mod:`.revision_entities`)
----------------------------------------------------------------------------
``sensitivity/heatmap``
    ``Tensor`` of shape (modes, parameters), dimensions named ``mode`` and
    ``parameter``: the normalised sensitivity (p / f) ∂f/∂p of each mode
    (row i = mode i + 1, as in the spectrum table) to each parameter
    (columns in the order of ``sensitivity/table``), dimensionless, so
    that one colour scale fits all parameters. ``value_range`` is
    symmetric, ±max |value|, for the diverging colour map of :func:`view`.
    NaN (a rigid mode that stops being rigid, inactive parameters) is drawn
    as 0; the table says which.
``sensitivity/map``, ``sensitivity/map/cells``, ``sensitivity/map/labels``
    What the view shows: a ``Transform3D`` scaling (column, row) into a
    fixed scene; an RGBA ``Image`` of one pixel per cell (blue lowers f,
    grey 0 or NaN, yellow raises f; full colour at ±max |value|), then a
    white column and the colour key (+max at the top to -max, one
    pixel per row); the row labels ``5: 1779.4 Hz``, the column numbers of
    ``sensitivity/table`` and the key's values.
``sensitivity/table``
    Markdown ``TextDocument``: the column order (index, parameter, unit,
    value, inactive or not), then the table of normalised values (4
    digits), mode by mode, with multiplicities.
"""

import math

import numpy as np

from planet_gear_ros.rerun_output.columns import one_row

HEATMAP = 'sensitivity/heatmap'
MAP = 'sensitivity/map'
TABLE = 'sensitivity/table'
VIEW_NAME = ('Sensitivities (p/f) df/dp / 1 (% per %): modes (rows) x parameters '
             '(columns, see the table)')
#: Scene of the map: the cells fill WIDTH x HEIGHT, the key sits right of them.
WIDTH, HEIGHT = 8.0, 8.0
BOUNDS = ([-2.4, WIDTH + 1.8], [-1.1, HEIGHT + 0.4])
LOWERS, ZERO, RAISES = (40, 90, 200), (225, 225, 225), (235, 175, 0)
TEXT_COLOR = (70, 70, 70)


def view():
    """Return the blueprint views: the heat map above its legend (place beside the spectrum)."""
    import rerun.blueprint as rrb
    return rrb.Vertical(
        rrb.Spatial2DView(origin='sensitivity', name=VIEW_NAME,
                          visual_bounds=rrb.VisualBounds2D(x_range=BOUNDS[0],
                                                           y_range=BOUNDS[1])),
        rrb.TextDocumentView(origin=TABLE, name='Sensitivity columns'),
        row_shares=[2, 1])


def colours(values, top):
    """
    Return the RGB (uint8) of ``values`` on the diverging scale of ±``top``.

    Blue lowers f, yellow raises it, light grey 0 (and NaN).
    """
    t = np.clip(np.nan_to_num(np.asarray(values, dtype=float), nan=0.0) / top, -1.0, 1.0)
    t = t[..., None]
    zero, lowers, raises = (np.array(c, dtype=float) for c in (ZERO, LOWERS, RAISES))
    rgb = np.where(t < 0, zero + (lowers - zero) * -t, zero + (raises - zero) * t)
    return np.rint(rgb).astype(np.uint8)


def _log_map(rr, stream, revision_number, table, top):
    """Log the view's heat map: cells, a gap and the key in one RGBA image, one label set."""
    values = np.asarray(table.normalised, dtype=np.float64)
    modes, columns = values.shape
    # Few entities: each row costs Rerun some milliseconds, whatever its size.
    image = np.zeros((modes, columns + 2, 4), dtype=np.uint8)
    image[:, :columns, :3] = colours(values, top)
    image[:, -1, :3] = colours(np.linspace(top, -top, modes)[:, None], top)[:, 0]
    # The gap white: the viewer draws a transparent pixel black.
    image[:, columns, :3] = 255
    image[..., 3] = 255
    sx, sy = WIDTH / (columns + 2), HEIGHT / modes
    one_row(rr, stream, MAP, revision_number, rr.Transform3D(scale=[sx, sy, 1.0]))
    one_row(rr, stream, f'{MAP}/cells', revision_number, rr.Image(image))
    # Labels in cell units; Rerun centres a label below its point.
    labels = [((-1.1 / sx, i + 0.3), f'{i + 1}: {f:.1f} Hz')
              for i, f in enumerate(table.frequencies_hz)]
    labels += [((j + 0.5, -0.45 / sy), str(j)) for j in range(columns)]
    labels += [((columns / 2, -0.9 / sy), 'parameter (column of the table below)'),
               ((-1.1 / sx, -0.45 / sy), 'mode: f'),
               ((columns + 1.5, -0.45 / sy), '(p/f) df/dp'),
               ((columns + 2 + 1.0 / sx, 0.3), f'+{top:.3g} raises f'),
               ((columns + 2 + 0.3 / sx, modes / 2 - 0.2), '0'),
               ((columns + 2 + 1.0 / sx, modes - 0.7), f'-{top:.3g} lowers f')]
    positions, texts = zip(*labels)
    one_row(rr, stream, f'{MAP}/labels', revision_number,
            rr.Points2D(positions, labels=texts, colors=[TEXT_COLOR],
                        radii=[rr.Radius.ui_points(0.1)], show_labels=True))


def _cell(value):
    return '' if math.isnan(value) else f'{value:.4g}'


def _colour_range(table):
    """Half-width of the heat map's symmetric colour range: max |(p/f) df/dp|, NaN as 0."""
    values = np.nan_to_num(np.asarray(table.normalised, dtype=np.float64), nan=0.0)
    return float(np.abs(values).max(initial=0.0)) or 1.0


def sensitivity_markdown(revision, table):
    """Markdown of ``table``: the column order, then the normalised values per mode."""
    lines = [f'### Frequency sensitivities (revision {revision})', '',
             'Heat map: (p / f) df/dp, % change of f per % change of p; rows = modes, '
             'columns in this order. Within a multiple frequency the values are its '
             'one-sided derivatives (how it splits), ascending. Colours: yellow raises f, '
             f'blue lowers it, full colour at ±{_colour_range(table):.3g}, grey near 0 '
             '(also NaN, left empty below).', '',
             '| column | parameter | unit | value |', '|---:|:---|:---|---:|']
    lines += [f'| {j} | {name} | {table.units[j]} | {table.values[j]:g} |'
              for j, name in enumerate(table.parameters)]
    # Below the table, where they wrap (a column of them ran off the view).
    notes = [f'* column {j} ({name}), NaN: {table.inactive[name]}'
             for j, name in enumerate(table.parameters) if name in table.inactive]
    lines += [''] + notes if notes else []
    lines += ['', '| mode | f / Hz | mult. | ' + ' | '.join(
        str(j) for j in range(len(table.parameters))) + ' |',
        '|---:|---:|---:|' + '---:|' * len(table.parameters)]
    for i, row in enumerate(table.normalised.tolist()):
        lines.append(f'| {i + 1} | {table.frequencies_hz[i]:.2f} | {table.multiplicity[i]} | '
                     + ' | '.join(_cell(x) for x in row) + ' |')
    return '\n'.join(lines) + '\n'


def log_sensitivities(rr, stream, revision_number, table):
    """
    Log the heat map and table of ``table`` as revision ``revision_number``.

    Parameters
    ----------
    rr : module
        ``rerun``.
    stream : rerun.RecordingStream
        Where to log.
    revision_number : int
        The ``revision`` timeline value.
    table : Sensitivities
        ``Revision.sensitivities``.

    """
    values = np.nan_to_num(np.asarray(table.normalised, dtype=np.float64), nan=0.0)
    top = _colour_range(table)
    one_row(rr, stream, HEATMAP, revision_number,
            rr.Tensor(values, dim_names=['mode', 'parameter'], value_range=(-top, top)))
    _log_map(rr, stream, revision_number, table, top)
    one_row(rr, stream, TABLE, revision_number,
            rr.TextDocument(sensitivity_markdown(revision_number, table),
                            media_type=rr.MediaType.MARKDOWN))
