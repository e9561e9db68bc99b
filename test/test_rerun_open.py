# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""What a recording shows on first open: whole diagrams, data on every timeline, units."""

import numpy as np
import pytest

from planet_gear_ros.core import ParameterError, Parameters
from planet_gear_ros.core.revision import compute_revision
from planet_gear_ros.core.units import RPM_PER_RAD_S
from planet_gear_ros.rerun_output import record_file
from planet_gear_ros.rerun_output.campbell import CLASS_COLORS, OPERATING_COLOR, record_campbell
from planet_gear_ros.rerun_output.campbell_chart import BOUNDS, campbell_chart
from planet_gear_ros_testing.rrd_reader import blueprint_values, read_rows

HEADER = ('spectrum/chart/bars', 'spectrum/table', 'parameters', 'gearbox/sun',
          'campbell/chart', 'campbell/chart/modes', 'campbell/table', 'sensitivity/heatmap',
          'sensitivity/table')


def _of(values, component):
    return [v for (_, name), v in values.items() if name == component]


@pytest.fixture(scope='module')
def operations():
    """Return the operation analyses of both formulations' defaults."""
    return {model: compute_revision(Parameters(model=model)).operation
            for model in ('pust_pesek_radolfova', 'lin_parker')}


def test_campbell_file_opens_on_the_whole_diagram_with_units(operations, tmp_path):
    path = tmp_path / 'campbell.rrd'
    operation = operations['pust_pesek_radolfova']
    record_campbell(operation, path)
    values = blueprint_values(path)
    (bounds,) = _of(values, 'VisualBounds2D:range')
    assert bounds[0] == {'x_range': list(BOUNDS[0]), 'y_range': list(BOUNDS[1])}
    assert _of(values, 'TimePanelBlueprint:timeline') == [['sim_time']]
    # No legend anywhere: a 2-D view has none, the time series views have theirs off.
    assert all(v == [False] for v in _of(values, 'PlotLegend:visible'))
    ((_, texts),) = read_rows(path, 'campbell/chart/labels', 'Points2D:labels', 'revision')
    assert {'input speed / rpm', 'f / Hz', '0', '2000', '6000'} <= set(texts)
    assert not any(t.startswith('#') for t in texts)
    ((_, (scale,)),) = read_rows(path, 'campbell/chart', 'Transform3D:scale', 'revision')
    chart = campbell_chart(operation.campbell)
    # The scene holds the axes exactly: 0..top rpm and 0..top Hz fill WIDTH x HEIGHT.
    assert scale[0] == pytest.approx(10.0 / 6000.0, rel=1e-6)
    assert scale[1] * chart.top_hz == pytest.approx(7.0, rel=1e-6)
    assert -BOUNDS[1][0] > 7.0 and BOUNDS[0][1] > 10.0      # titles and labels inside


def test_campbell_lines_labels_and_markers_are_told_apart(operations, tmp_path):
    path = tmp_path / 'campbell.rrd'
    operation = operations['pust_pesek_radolfova']
    record_campbell(operation, path)

    def row(entity, column):
        ((_, value),) = read_rows(path, f'campbell/chart/{entity}', column, 'revision')
        return value
    strips, names = row('modes', 'LineStrips2D:strips'), row('modes', 'LineStrips2D:labels')
    colors, radii = row('modes', 'LineStrips2D:colors'), row('modes', 'LineStrips2D:radii')
    cluster = [i for i, s in enumerate(strips) if abs(s[0][1] + 1779.39) < 0.01]
    # The four-fold 1779 Hz line: one stroke per class, nested (distinct widths and colours).
    assert len(cluster) == 3
    assert len({radii[i] for i in cluster}) == 3 and len({colors[i] for i in cluster}) == 3
    packed = {(c[0] << 24) | (c[1] << 16) | (c[2] << 8) | c[3] for c in CLASS_COLORS.values()}
    assert {colors[i] for i in cluster} <= packed
    assert names[cluster[0]] == 'modes 05-08: 1779.4 Hz (rotational, planet, 2 translational)'
    assert row('labels', 'Points2D:labels')[-3:] == ['1 x f_m', '2 x f_m', '3 x f_m']
    assert row('harmonics', 'LineStrips2D:labels') == ['1 x f_m', '2 x f_m', '3 x f_m']
    excited = [r for r in operation.critical_speeds if not r.suppressed]
    suppressed = [r for r in operation.critical_speeds if r.suppressed]
    points = row('critical/excited', 'Points2D:positions')
    np.testing.assert_allclose(sorted(p[0] for p in points),
                               sorted(r.speed * RPM_PER_RAD_S for r in excited), rtol=1e-6)
    assert len(row('critical/suppressed', 'LineStrips2D:strips')) == 2 * len(suppressed)
    hover = row('critical/excited', 'Points2D:labels')
    assert hover[0] == '1225 rpm: 3 x f_m meets mode 04 (rotational) at 1225.3 Hz, EXCITED'


def test_lin_parker_frequency_axis_ends_where_the_harmonics_do(operations):
    campbell = operations['lin_parker'].campbell
    chart = campbell_chart(campbell)
    reach = max(campbell.harmonics) * campbell.mesh_hz_per_rad_s * campbell.speeds_rad_s[-1]
    assert reach <= chart.top_hz <= 1.2 * reach            # 6336 Hz, not 13 kHz
    assert all(r.frequency_hz <= chart.top_hz for r in campbell.critical_speeds)
    above = [name for name in chart.above]
    assert any(name.startswith('mode 21: 13071.1 Hz') for name in above)
    # The speed-split pairs are two lines, each named with both frequencies.
    split = [line for line in chart.lines if line.modes in ((1,), (2,))]
    assert len(split) == 2
    assert split[0].name == ('mode 02: 727.3 Hz at rest, 707.2 Hz at top speed '
                             '(translational)')


def test_every_header_view_shows_on_every_timeline(tmp_path):
    path = tmp_path / 'default.rrd'
    record_file(Parameters(response_duration_s=0.002), path)
    for entity in HEADER:
        for timeline in ('sim_time', 'revision', 'wall_time'):
            column = ('TextDocument:text' if entity.endswith(('table', 'parameters'))
                      else 'Tensor:data' if entity.endswith('heatmap')
                      else 'Transform3D:scale' if entity == 'campbell/chart'
                      else 'LineStrips2D:strips')
            assert len(read_rows(path, entity, column, timeline)) == 1, (entity, timeline)


def test_heat_map_has_row_labels_column_numbers_and_a_colour_key(tmp_path):
    from planet_gear_ros.rerun_output.sensitivity import colours
    path = tmp_path / 'default.rrd'
    parameters = Parameters(response_duration_s=0.002)
    record_file(parameters, path)
    table = compute_revision(parameters).sensitivities
    ((_, (cells,)),) = read_rows(path, 'sensitivity/map/cells', 'Image:buffer', 'revision')
    ((_, (form,)),) = read_rows(path, 'sensitivity/map/cells', 'Image:format', 'revision')
    modes, columns = table.normalised.shape
    assert (form['height'], form['width']) == (modes, columns + 2)
    top = np.nanmax(np.abs(table.normalised))
    image = np.asarray(cells, dtype=np.uint8).reshape(modes, columns + 2, 4)
    np.testing.assert_array_equal(image[:, :columns, :3], colours(table.normalised, top))
    assert np.all(image[:, columns] == 255)            # a white gap, then the key
    np.testing.assert_array_equal(image[[0, -1], -1, :3], [(235, 175, 0), (40, 90, 200)])
    # The largest value in full colour, its sign in the hue (yellow up, blue down).
    i, j = np.unravel_index(np.nanargmax(np.abs(table.normalised)), table.normalised.shape)
    expected = (235, 175, 0) if table.normalised[i, j] > 0 else (40, 90, 200)
    assert tuple(image[i, j, :3]) == expected
    ((_, labels),) = read_rows(path, 'sensitivity/map/labels', 'Points2D:labels', 'revision')
    assert '5: 1779.4 Hz' in labels and [str(c) for c in range(columns)] == [
        t for t in labels if t.isdigit()][:columns]
    assert f'+{top:.3g} raises f' in labels and f'-{top:.3g} lowers f' in labels


def test_parameters_table_keeps_every_row_short():
    from planet_gear_ros.rerun_output.tables import LIST_CHARS, parameters_markdown
    parameters = Parameters()
    rows = [line for line in parameters_markdown(0, parameters).splitlines()
            if line.startswith('| ') and line.count('|') == 4]
    values = {row.split('|')[1].strip(): row.split('|')[2].strip() for row in rows}
    assert all(len(v) <= LIST_CHARS for v in values.values()), max(values.values(), key=len)
    count = len(parameters.sensitivity_parameters)
    assert values['sensitivity_parameters'].startswith('[ring_mesh_stiffness, ')
    assert values['sensitivity_parameters'].endswith(f'… {count - 1} more]')


def test_sweep_file_opens_on_the_whole_chart_and_every_chunk(tmp_path):
    from planet_gear_ros.rerun_output.transport.files import recording_file
    from planet_gear_ros.rerun_output.sweep import blueprint, BOUNDS, CHUNK_TIMELINE, view_name
    path = tmp_path / 'sweep.rrd'
    title = 'pin_stiffness / (N/m), log scale'
    with recording_file(path, 'sweep', lambda: blueprint(title)):
        pass
    values = blueprint_values(path)
    (bounds,) = _of(values, 'VisualBounds2D:range')
    assert bounds[0] == {'x_range': list(BOUNDS[0]), 'y_range': list(BOUNDS[1])}
    assert [view_name(title)] in _of(values, 'ViewBlueprint:display_name')
    # The points of every chunk, not the latest only: both ends unbounded.
    assert _of(values, 'VisibleTimeRanges:ranges') == [
        [{'timeline': CHUNK_TIMELINE, 'range': {'start': None, 'end': None}}]]
    assert _of(values, 'TimePanelBlueprint:timeline') == [[CHUNK_TIMELINE]]


def _order_strips(path, entity, revision=None):
    rows = read_rows(path, entity, 'LineStrips2D:strips', 'revision')
    return [np.asarray(s, dtype=float) for r, strips in rows
            if revision is None or r == revision for s in strips]


def test_order_curves_open_on_the_whole_speed_range_with_units(tmp_path):
    from planet_gear_ros.core.forced.operating import forced_operation
    from planet_gear_ros.rerun_output.order_curves import BOUNDS as SCENE, record_runup
    revision = compute_revision(Parameters())
    forced = forced_operation(revision, print)
    path = tmp_path / 'runup.rrd'
    record_runup(forced.run, forced.peaks, path)
    values = blueprint_values(path)
    # 2-D charts: fixed scenes holding the axes, no time axis and its ±1000 window.
    assert _of(values, 'VisualBounds2D:range') == [
        [{'x_range': list(SCENE[0]), 'y_range': list(SCENE[1])}]] * 2
    assert not _of(values, 'TimeAxis:view_range')
    curves = _order_strips(path, 'order_curves/mesh_force/chart/curves')
    assert len(curves) == len(forced.run.harmonics)
    assert curves[0][0, 0] == 0.0 and curves[0][-1, 0] == pytest.approx(6000.0, rel=1e-6)
    ((_, texts),) = read_rows(path, 'order_curves/mesh_force/chart/labels', 'Points2D:labels',
                              'revision')
    assert {'input speed / rpm', 'F / N', '0', '6000', 'harmonic 1', 'harmonic 3'} <= set(texts)
    assert not any(t.startswith('#') for t in texts)
    ((_, (scale,)),) = read_rows(path, 'order_curves/mesh_force/chart', 'Transform3D:scale',
                                 'revision')
    assert scale[0] * 6000.0 == pytest.approx(10.0, rel=1e-6)
    top = np.max(forced.run.mesh_force_rms)
    assert 7.0 / 1.3 < scale[1] * top <= 7.0               # the highest peak inside
    ((_, factor),) = read_rows(path, 'order_curves/dynamic_factor/chart/labels', 'Points2D:labels',
                               'revision')
    assert {'K_v / 1', 'K_v'} <= set(factor)


@pytest.mark.parametrize('model', ['pust_pesek_radolfova', 'lin_parker'])
def test_record_holds_the_predicted_order_curves_in_a_run_up_tab(model, tmp_path):
    from planet_gear_ros.core.forced.operating import forced_operation
    from planet_gear_ros.rerun_output.order_curves import FORCE_VIEW
    from planet_gear_ros.rerun_output.blueprint import RUNUP
    parameters = Parameters(model=model, response_duration_s=0.002)
    path = tmp_path / 'default.rrd'
    record_file(parameters, path)
    forced = forced_operation(compute_revision(parameters), print)
    curves = _order_strips(path, 'order_curves/mesh_force/chart/curves')
    np.testing.assert_allclose(np.array([c[:, 1] for c in curves]).T,
                               -forced.run.mesh_force_rms, rtol=1e-6)
    # On every timeline, as a revision's header.
    for timeline in ('sim_time', 'revision', 'wall_time'):
        for entity in ('order_curves/mesh_force/chart/curves', 'order_curves/table'):
            column = 'TextDocument:text' if entity.endswith('table') else 'LineStrips2D:strips'
            assert len(read_rows(path, entity, column, timeline)) == 1, (entity, timeline)
    values = blueprint_values(path)
    names = [v[0] for v in _of(values, 'ViewBlueprint:display_name')
             + _of(values, 'ContainerBlueprint:display_name')]
    assert RUNUP in names and FORCE_VIEW in names


@pytest.mark.parametrize('low_rpm', [0.0, 1000.0])
def test_the_operating_range_is_shaded_and_named(tmp_path, low_rpm):
    p = Parameters(min_operating_speed=low_rpm / RPM_PER_RAD_S)
    operation = compute_revision(p).operation
    path = tmp_path / 'campbell.rrd'
    record_campbell(operation, path, parameters=p)

    def row(entity, column):
        ((_, value),) = read_rows(path, f'campbell/chart/{entity}', column, 'revision')
        return value
    top_hz = campbell_chart(operation.campbell).top_hz
    # 2 x 2 pixels of one colour stretched over [low, 6000] rpm x [0, top] Hz.
    (translation,), (scale,) = (row('band', f'Transform3D:{c}') for c in ('translation', 'scale'))
    np.testing.assert_allclose(translation, [low_rpm, -top_hz, 0.0], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(scale, [(6000.0 - low_rpm) / 2, top_hz / 2, 1.0], rtol=1e-6)
    (pixels,) = row('band', 'Image:buffer')
    assert list(pixels) == list(OPERATING_COLOR) * 4
    name = f'operating range {low_rpm:.0f}-6000 rpm'
    assert name in row('labels', 'Points2D:labels')
    ((_, (table,)),) = read_rows(path, 'campbell/table', 'TextDocument:text', 'revision')
    below = ': the critical speeds below it are passed in run-up only' if low_rpm else \
        ', from standstill'
    assert f'{name.capitalize()} (shaded){below}.' in table


def test_an_operating_range_above_the_top_speed_is_refused():
    with pytest.raises(ParameterError, match='min_operating_speed.*must not exceed '
                                             'max_input_speed'):
        Parameters(min_operating_speed=700.0)
