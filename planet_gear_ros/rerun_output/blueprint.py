# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The default blueprint of the node's recordings and of ``record``: its tabs.

* **Vibration** (response over ``sim_time``): the spectrum chart with the
  tables in tabs, the gearbox drawing (fixed scale, in the carrier's frame)
  and the modal coordinates, translations and rotations, each plot with its
  unit in its name;
* **Operation**: the Campbell diagram (2-D geometry, axes in rpm and Hz)
  and the live input speed and separation margin (over ``wall_time``), with
  the table of critical speeds;
* **Modes** (:mod:`.mode_shapes`): one view per vibrating mode, named by
  its number, frequency, class and wave number, animated over one period
  on the timeline ``mode_phase_deg`` (scrub it, or raise the time panel's
  speed: it opens at PLAYBACK_SPEED, chosen for ``sim_time``);
* **Run-up (order curves)** (:mod:`.order_curves`): the predicted dynamic
  mesh force per harmonic and the dynamic factor over input speed (2-D
  charts in rpm and N), the resonance peaks;
* **Measured run-up** (:mod:`.measured`): a run-up identified from the
  node's ``vibration``, each line's amplitude over ``input_speed_rpm`` with
  the prediction and the peaks, beside the identified resonances;
* **Sensitivities & fit**: the spectrum chart beside the labelled heat map
  of (p/f) df/dp (one row per mode, a colour key) and its columns; then
  the node's last fit to measured frequencies and its residuals.

The header of a revision (chart, tables, drawing, diagram, heat map) shows
on every timeline. Rerun 0.41 plots a time series over the time panel's
timeline only, so the plots over ``wall_time`` say in their names that it
must be selected. The time panel opens
on ``sim_time``, collapsed and paused at the start of the response, where
the motion is largest, and plays in a loop at PLAYBACK_SPEED (1 ms of
simulated time per second: an 856 Hz mode swings about once a second).
"""

import math

from planet_gear_ros.rerun_output import (campbell, fit, measured, order_curves,
                                          sensitivity, sensor)
from planet_gear_ros.rerun_output.chart import BOUNDS
from planet_gear_ros.rerun_output.columns import WALL_TIMELINE
from planet_gear_ros.rerun_output.mode_shapes import MODE_PHASE_TIMELINE

PLAYBACK_SPEED = 1e-3
VIBRATION = 'Vibration'
OPERATION = 'Operation'
DESIGN = 'Sensitivities & fit'
RUNUP = 'Run-up (order curves)'
MODES = f'Modes (one period each: scrub timeline {MODE_PHASE_TIMELINE})'
#: Columns of the Modes tab at most: a view ~400 px wide in a 1600 px window.
MODE_COLUMNS = 4


def _spectrum_chart(rrb):
    return rrb.Spatial2DView(origin='spectrum/chart', name='Natural frequencies f / Hz',
                             visual_bounds=rrb.VisualBounds2D(x_range=BOUNDS[0],
                                                              y_range=BOUNDS[1]))


def _vibration(rrb, extent):
    bound = 1.2 * extent
    hidden = rrb.PlotLegend(visible=False)
    return rrb.Horizontal(
        rrb.Vertical(
            _spectrum_chart(rrb),
            rrb.Tabs(rrb.TextDocumentView(origin='spectrum/table', name='Spectrum'),
                     rrb.TextDocumentView(origin='parameters', name='Parameters'),
                     rrb.TextDocumentView(origin='response/dof', contents='$origin',
                                          name='Coordinates')),
            row_shares=[1, 1]),
        rrb.Vertical(
            rrb.Spatial2DView(origin='gearbox', name='Gearbox (amplified; in the carrier frame)',
                              visual_bounds=rrb.VisualBounds2D(x_range=[-bound, bound],
                                                               y_range=[-bound, bound])),
            rrb.TimeSeriesView(origin='response/modal',
                               name='Modal coordinates η / kg^½·µm', plot_legend=hidden),
            row_shares=[1.4, 1]),
        # Stacked at full height and width: Rerun labels a value axis at steps
        # of a power of ten only, and only where they are some 30 px apart (a
        # swing of ±0.8 µm gets its 0.1 µm labels in a plot ~500 px tall), and
        # a narrow time axis gets no labels at all.
        rrb.Vertical(
            rrb.TimeSeriesView(origin='response/dof/translations',
                               name='Translations / µm', plot_legend=hidden),
            rrb.TimeSeriesView(origin='response/dof/rotations', name='Rotations / µrad',
                               plot_legend=hidden)),
        column_shares=[1, 1, 1.4], name=VIBRATION)


def _operation(rrb):
    # Short enough for the column: a longer hint was cut after 'wa'.
    over_time = f'(timeline {WALL_TIMELINE})'
    # The table under the diagram, where its eight columns fit.
    return rrb.Horizontal(
        rrb.Vertical(campbell.view(rrb),
                     rrb.TextDocumentView(origin='campbell/table', name='Critical speeds'),
                     row_shares=[2, 1]),
        rrb.Vertical(
            rrb.TimeSeriesView(origin='operation/input_speed_rpm',
                               name=f'Input speed / rpm {over_time}',
                               plot_legend=rrb.PlotLegend(visible=False)),
            rrb.TimeSeriesView(origin='operation/margin_percent',
                               name=f'Separation margin / % {over_time}',
                               plot_legend=rrb.PlotLegend(visible=False))),
        sensor.view(rrb),
        column_shares=[2, 1.2, 1.5], name=OPERATION)


def _modes(rrb, modes):
    # No visual bounds of their own (a view's costs ~0.25 ms and 2 kB to
    # encode, 15-20 of them a tenth of the recording's logging): each view
    # fits the pitch circles at rest and the ring's tick, which the marks
    # stay within. Square-ish, at most MODE_COLUMNS wide: the names
    # (frequency, class, wave number, whirl) fit, more rows do not cut them.
    columns = max(1, min(MODE_COLUMNS, math.ceil(math.sqrt(len(modes)))))
    # One query for every view (each would convert its own list again).
    contents = rrb.archetypes.ViewContents(query=['$origin', '/modes/rest'])
    return rrb.Grid(*[rrb.Spatial2DView(origin=entity, contents=contents, name=title)
                      for entity, title in modes], grid_columns=columns, name=MODES)


def blueprint(extent, modes=()):
    """
    Lay out the tabs of the module docstring.

    Parameters
    ----------
    extent : float
        Largest drawn radius in m: the drawing shows ±1.2 ``extent``, fixed,
        so that its scale does not change from frame to frame.
    modes : sequence of (str, str)
        Entity and view name of every vibrating mode
        (:func:`.mode_shapes.mode_views`): a view each in the *Modes* tab.

    """
    import rerun.blueprint as rrb
    tabs = [_vibration(rrb, extent)]
    if modes:
        tabs.append(_modes(rrb, modes))
    return rrb.Blueprint(
        rrb.Tabs(*tabs, _operation(rrb), order_curves.tab(rrb, RUNUP), measured.view(rrb),
                 # The spectrum beside the heat map: its rows are those modes.
                 rrb.Horizontal(_spectrum_chart(rrb), sensitivity.view(), fit.view(),
                                column_shares=[1, 2, 1], name=DESIGN), active_tab=0),
        rrb.TimePanel(timeline='sim_time', state='collapsed', play_state='paused',
                      playback_speed=PLAYBACK_SPEED, loop_mode='all'),
        collapse_panels=True)
