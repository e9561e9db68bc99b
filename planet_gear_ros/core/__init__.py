# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
ROS-independent modal model of the planetary gearbox (numpy, scipy).

Nouns: :class:`Parameters` (validated, from :data:`SCHEMA`), :class:`Model`
(M, K, DOF labels), :class:`Spectrum` (frequencies, clusters, modes), the
response (:func:`iter_response`) and design sweeps (:func:`sweep`). Imports
nothing from ROS or Rerun.
"""

from planet_gear_ros.core.batch import Sweep, frequencies, sweep
from planet_gear_ros.core.model import (Model, build_model, dof_labels, geometry_warnings,
                                        planet_wing_radial, radial_mesh_stiffness)
from planet_gear_ros.core.parameters import (ParameterError, Parameters, SCHEMA, SPECS,
                                             load_ros_yaml, to_ros_yaml)
from planet_gear_ros.core.response import (Excitation, ResponseChunk, iter_response,
                                           sampling, simulate)
from planet_gear_ros.core.spectrum import (Cluster, Spectrum, UnstableError, mistune,
                                           solve, spectrum)

__all__ = [
    'Cluster', 'Excitation', 'Model', 'ParameterError', 'Parameters', 'ResponseChunk',
    'SCHEMA', 'SPECS', 'Spectrum', 'Sweep', 'UnstableError', 'build_model', 'dof_labels',
    'frequencies', 'geometry_warnings', 'iter_response', 'load_ros_yaml', 'mistune',
    'planet_wing_radial', 'radial_mesh_stiffness', 'sampling', 'simulate', 'solve',
    'spectrum', 'sweep', 'to_ros_yaml',
]
