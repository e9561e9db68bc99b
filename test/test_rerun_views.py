# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""What the recording tells the viewer: blueprint, series settings, chart, labels."""

import math

import numpy as np
import pytest

from planet_gear_ros.core import modal_analysis, Parameters
from planet_gear_ros.core.revision import compute_revision
from planet_gear_ros.rerun_output import record_file
from planet_gear_ros.rerun_output.palette import lab
from planet_gear_ros_testing.rrd_reader import read_rows, read_scalars, read_static

SERIES = ('response/modal', 'response/dof/translations', 'response/dof/rotations')


@pytest.fixture(scope='module')
def recordings(tmp_path_factory):
    """Record the defaults, mode 5 alone and eight planets: {name: (p, spectrum, path)}."""
    folder = tmp_path_factory.mktemp('views')
    settings = {'default': {}, 'mode5': {'response_excitation': 'mode 5'},
                'eight': {'planet_count': 8, 'response_duration_s': 0.005}}
    result = {}
    for name, values in settings.items():
        parameters = Parameters(**values)
        record_file(parameters, folder / f'{name}.rrd')
        result[name] = (parameters, modal_analysis(parameters), folder / f'{name}.rrd')
    return result


def views(path):
    """Return the views of the blueprint: {name: {name, class, origin, legend}}."""
    from rerun.chunk import RrdReader
    reader = RrdReader(str(path))
    (store,) = reader.blueprints()
    found, legends = {}, {}
    for chunk in reader.stream(store=store):
        batch = chunk.to_record_batch()
        values = {name: batch.column(name).to_pylist()[-1] for name in batch.schema.names
                  if ':' in name}
        if 'ViewBlueprint:display_name' in values:
            found[chunk.entity_path] = {'name': values['ViewBlueprint:display_name'][0],
                                        'class': values['ViewBlueprint:class_identifier'][0],
                                        'origin': values['ViewBlueprint:space_origin'][0]}
        if 'PlotLegend:visible' in values:
            legends[chunk.entity_path.rsplit('/', 1)[0]] = values['PlotLegend:visible'][0]
    return {v['name']: dict(v, legend=legends.get(path)) for path, v in found.items()}


def timelines(path):
    """Return the names of the timelines of the recording's data."""
    from rerun.chunk import RrdReader
    names = set()
    for chunk in RrdReader(str(path)).stream():
        names |= {n for n in chunk.to_record_batch().schema.names if ':' not in n}
    return names - {'rerun.controls.RowId'}


def rgb(packed):
    """(r, g, b) of Rerun's packed 0xRRGGBBAA colours."""
    return [((c >> 24) & 255, (c >> 16) & 255, (c >> 8) & 255) for c in packed]


def markdown(path, entity):
    """Return the TextDocument of revision 0 at ``entity``."""
    ((_, text),) = read_rows(path, entity, 'TextDocument:text', 'revision')
    return text[0]


def test_pure_radial_mode_is_drawn_and_logged_without_rotations(recordings):
    parameters, spectrum, path = recordings['mode5']
    for body in ['ring', 'sun'] + [f'planets/{k}' for k in range(1, 5)]:
        quaternions = np.array([v[0] for _, v in read_rows(path, f'gearbox/{body}',
                                                           'Transform3D:quaternion')])
        angles = 2 * np.arctan2(quaternions[:, 2], quaternions[:, 3])
        assert np.max(np.abs(angles)) < 1e-6, body     # float32 rounding of an exact 0
    moves = np.array([v[0] for _, v in read_rows(path, 'gearbox/planets/1',
                                                 'Transform3D:translation')])
    assert np.ptp(moves[:, 1]) > 0.1 * parameters.planet_radius   # the breathing is drawn
    _, rotations = read_scalars(path, 'response/dof/rotations')
    _, translations = read_scalars(path, 'response/dof/translations')
    assert np.all(rotations == 0.0) and np.max(np.abs(translations)) > 0.1   # µm
    assert 'rotations below 1e-06 of the translations' in markdown(path, 'parameters')


def test_every_series_aggregates_min_max(recordings):
    import rerun as rr
    _, _, path = recordings['default']
    for entity in SERIES:
        assert (read_static(path, entity, 'SeriesLines:aggregation_policy')
                == [rr.components.AggregationPolicy.MinMax.value]), entity


def test_units_views_legends_colours(recordings):
    _, spectrum, path = recordings['default']
    shown = views(path)
    series_views = {v['origin']: v for v in shown.values() if v['class'] == 'TimeSeries'}
    assert set(SERIES) <= set(series_views)
    assert series_views['response/modal']['name'].endswith('/ kg^½·µm')
    assert series_views['response/dof/translations']['name'] == 'Translations / µm'
    assert series_views['response/dof/rotations']['name'] == 'Rotations / µrad'
    assert all(v['legend'] is False for v in series_views.values())   # nothing covers a plot
    visible = read_static(path, 'response/modal', 'SeriesLines:visible_series')
    assert visible == [bool(f > 0) for f in spectrum.frequencies_hz]  # rigid mode hidden
    names = markdown(path, 'response/dof')
    assert all(f'| {label} |' in names for label in spectrum.dof_labels)
    _, eight, eight_path = recordings['eight']
    for entity, count in zip(SERIES, (28, 18, 10)):
        colors = rgb(read_static(eight_path, entity, 'SeriesLines:colors'))
        assert len(colors) == count == len(read_static(eight_path, entity, 'SeriesLines:names'))
        values = lab(colors)
        distance = np.linalg.norm(values[:, None] - values[None], axis=2)
        assert np.min(distance[~np.eye(count, dtype=bool)]) >= 15.0, entity


def test_chart_tables_and_planet_labels(recordings):
    parameters, spectrum, path = recordings['default']
    f = spectrum.frequencies_hz
    (name,) = [v['name'] for v in views(path).values() if v['origin'] == 'spectrum/chart']
    assert name == 'Natural frequencies f / Hz'
    ((_, texts),) = read_rows(path, 'spectrum/chart/labels', 'Points2D:labels', 'revision')
    ((_, positions),) = read_rows(path, 'spectrum/chart/labels', 'Points2D:positions',
                                  'revision')
    ((_, bars),) = read_rows(path, 'spectrum/chart/bars', 'LineStrips2D:strips', 'revision')
    ((_, radii),) = read_rows(path, 'spectrum/chart/bars', 'LineStrips2D:radii', 'revision')
    ((_, grid),) = read_rows(path, 'spectrum/chart/grid', 'LineStrips2D:strips', 'revision')
    assert {'mode number', 'f / Hz'} <= set(texts)
    mode_x = {int(t): p[0] for t, p in zip(texts, positions) if t.isdigit() and p[0] > 0}
    assert sorted(mode_x) == list(range(1, len(f) + 1))
    ticks = sorted(float(t) for t, p in zip(texts, positions) if t.isdigit() and p[0] < 0)
    lines = sorted(-line[0][1] for line in grid)
    hz_per_unit = (ticks[-1] - ticks[1]) / (lines[-1] - lines[0])
    vibrating = [i for i in range(len(f)) if f[i] > 0]
    for mode, bar, radius in zip(vibrating, bars, radii):
        assert bar[0][0] == bar[1][0] == pytest.approx(mode_x[mode + 1])
        assert -(bar[1][1] - radius) * hz_per_unit == pytest.approx(f[mode], rel=1e-6)
    table = markdown(path, 'parameters')
    rate = 20 * f[-1]
    duration = 5 / (parameters.modal_damping_ratio * 2 * math.pi * f[1])
    assert f'| response_sample_rate_hz | {rate:.6g} (0: automatic) | Hz |' in table
    row = [line for line in table.splitlines() if line.startswith('| response_duration_s |')]
    assert float(row[0].split('|')[2].split()[0]) == pytest.approx(duration, rel=1e-4)
    assert '(0: automatic)' in row[0]
    for k in range(1, parameters.planet_count + 1):
        assert read_rows(path, f'gearbox/planets/{k}', 'Points2D:labels',
                         'revision')[0][1] == [str(k)]
    classes = markdown(path, 'spectrum/table')
    assert 'rotational**: planets in phase, wave number k = 0' in classes
    assert 'translational**: wave number k = 1' in classes
    assert 'planet**: wave number k ≥ 2' in classes
    modal_names = read_static(path, 'response/modal', 'SeriesLines:names')
    assert modal_names[4] == 'mode 05: 1779.4 Hz, rotational (k = 0)'


def test_campbell_operation_and_sensitivity_views_are_laid_out_with_units(recordings):
    parameters, spectrum, path = recordings['default']
    shown = {v['origin']: v for v in views(path).values()}
    campbell = shown['campbell']
    assert campbell['class'] == '2D'
    assert 'frequency f / Hz' in campbell['name'] and 'input speed / rpm' in campbell['name']
    # The live plots need wall_time, and say so in the view.
    assert (shown['operation/input_speed_rpm']['name']
            == 'Input speed / rpm (timeline wall_time)')
    assert (shown['operation/margin_percent']['name']
            == 'Separation margin / % (timeline wall_time)')
    assert shown['campbell/table']['class'] == 'TextDocument'
    assert shown['sensitivity']['class'] == '2D'       # the labelled map, not a tensor view
    assert '(p/f) df/dp' in shown['sensitivity']['name']
    assert shown['sensitivity/table']['class'] == 'TextDocument'
    # The node's fits (none in a CLI recording) have their place beside it.
    assert shown['fit/result']['class'] == 'TextDocument'
    assert shown['fit/residual_hz']['class'] == 'BarChart'
    assert '/ Hz' in shown['fit/residual_hz']['name']
    # The views have data: the revision's Campbell diagram and heat map are in the recording.
    ((_, strips),) = read_rows(path, 'campbell/chart/modes', 'LineStrips2D:strips', 'revision')
    at_rest = sorted({round(-strip[0][1], 6) for strip in strips})
    vibrating = spectrum.frequencies_hz[spectrum.frequencies_hz > 0]
    np.testing.assert_allclose(at_rest, np.unique(np.round(vibrating, 6)), rtol=1e-6)
    ((revision, cell),) = read_rows(path, 'sensitivity/heatmap', 'Tensor:data', 'revision')
    assert revision == 0 and cell[0]['shape'][0] == len(spectrum.frequencies_hz)
    # The colour key gives the full-colour value: the largest |(p/f) df/dp| of the revision.
    normalised = compute_revision(parameters).sensitivities.normalised
    top = np.nanmax(np.abs(normalised))
    assert f'yellow raises f, blue lowers it, full colour at ±{top:.3g}' in markdown(
        path, 'sensitivity/table')
    assert 'black dot' in markdown(path, 'campbell/table')     # the key of the diagram
    # Beside the response (sim_time) and the live operating point (wall_time) too.
    ((at, _),) = read_rows(path, 'campbell/table', 'TextDocument:text', 'sim_time')
    assert int(at) == 0
    assert len(read_rows(path, 'campbell/table', 'TextDocument:text', 'wall_time')) == 1
    assert 'input_speed_rpm' not in timelines(path)       # nothing needs its own timeline


def test_21_mode_numbers_on_one_row_every_second_one():
    from planet_gear_ros.rerun_output.chart import spectrum_chart
    f = np.linspace(0.0, 13000.0, 21)
    chart = spectrum_chart(f, [(0, 0, 0)] * 21)
    numbers = [(p, t) for p, t, _ in chart.labels if t.isdigit() and p[1] > 0]
    assert [t for _, t in numbers] == [str(i) for i in range(1, 22, 2)]
    assert len({p[1] for p, _ in numbers}) == 1                  # one row
    few = spectrum_chart(f[:16], [(0, 0, 0)] * 16)
    assert [t for p, t, _ in few.labels if t.isdigit() and p[1] > 0] == [
        str(i) for i in range(1, 17)]
