# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The default blueprint of the node's recordings and of ``record``: three tabs.

* **Vibration** (timeline ``sim_time``): the spectrum chart with the tables
  in tabs, the gearbox drawing (fixed scale) and the modal coordinates,
  translations and rotations, each plot with its unit in its name;
* **Operation**: the Campbell diagram (timeline ``input_speed_rpm``) and the
  live input speed and separation margin (timeline ``wall_time``), with the
  table of critical speeds, and the virtual sensor (:mod:`.sensor`: its
  signal on timeline ``sensor_time``, its predicted lines);
* **Sensitivities & fit**: the spectrum chart beside the heat map of
  (p/f) df/dp (one row per mode) and its columns; then the node's last
  fit to measured frequencies and its residuals.

Rerun 0.41 plots a time series over the time panel's timeline only, so
each plot says which timeline it needs in its name. The time panel opens
on ``sim_time``, collapsed and paused at the start of the response, where
the motion is largest, and plays in a loop at PLAYBACK_SPEED (1 ms of
simulated time per second: an 856 Hz mode swings about once a second).
"""

from planet_gear_ros.rerun_output import campbell, fit, sensitivity, sensor
from planet_gear_ros.rerun_output.chart import BOUNDS
from planet_gear_ros.rerun_output.operating_point import WALL_TIMELINE

PLAYBACK_SPEED = 1e-3
VIBRATION = 'Vibration'
OPERATION = 'Operation'
DESIGN = 'Sensitivities & fit'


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
            rrb.Spatial2DView(origin='gearbox', name='Gearbox (amplified)',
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
    over_time = f'(timeline {WALL_TIMELINE})'
    return rrb.Horizontal(
        rrb.TimeSeriesView(origin='campbell', contents=['$origin/**', '- /campbell/table'],
                           name=f'{campbell.VIEW_NAME} (timeline {campbell.SPEED_TIMELINE})',
                           plot_legend=rrb.PlotLegend(visible=False),
                           # The whole speed range, not a window around the cursor.
                           axis_x=rrb.TimeAxis(view_range=rrb.TimeRange(
                               start=rrb.TimeRangeBoundary.infinite(),
                               end=rrb.TimeRangeBoundary.infinite()))),
        rrb.Vertical(
            rrb.TimeSeriesView(origin='operation/input_speed_rpm',
                               name=f'Input speed / rpm {over_time}',
                               plot_legend=rrb.PlotLegend(visible=False)),
            rrb.TimeSeriesView(origin='operation/margin_percent',
                               name=f'Separation margin / % {over_time}',
                               plot_legend=rrb.PlotLegend(visible=False)),
            rrb.TextDocumentView(origin='campbell/table', name='Critical speeds'),
            row_shares=[1, 1, 2]),
        sensor.view(rrb),
        column_shares=[2, 1, 1.5], name=OPERATION)


def blueprint(extent):
    """
    Lay out the three tabs of the module docstring.

    Parameters
    ----------
    extent : float
        Largest drawn radius in m: the drawing shows ±1.2 ``extent``, fixed,
        so that its scale does not change from frame to frame.

    """
    import rerun.blueprint as rrb
    return rrb.Blueprint(
        rrb.Tabs(_vibration(rrb, extent), _operation(rrb),
                 # The spectrum beside the heat map: its rows are those modes.
                 rrb.Horizontal(_spectrum_chart(rrb), sensitivity.view(), fit.view(),
                                column_shares=[1, 2, 1], name=DESIGN), active_tab=0),
        rrb.TimePanel(timeline='sim_time', state='collapsed', play_state='paused',
                      playback_speed=PLAYBACK_SPEED, loop_mode='all'),
        collapse_panels=True)
