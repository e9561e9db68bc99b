# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The one definition of an *excited* critical speed: the meshes drive the mode.

A (harmonic l, mode j) pair is driven where the modal participation
(:mod:`.participation`) of the sun meshes or of the ring meshes, each with a
unit transmission error at every planet (their phases from the planet
positions, Parker & Lin 2004), on the mode's cluster (its members of the
mode's wave number) exceeds
EXCITED_FRACTION: the mesh *can* drive it, whatever TE amplitudes are set
(those say how strongly, :mod:`.runup`). The phasing rule l z ≡ ±k (mod N)
(:class:`~planet_gear_ros.core.operation.gearing.Phasing`) stays the
explanation of the zeros of whole classes; the mesh geometry explains the
others (the paper's in-phase radial planet mode, which the tangential mesh
springs do not deflect). At a carrier speed the share is that of the
gyroscopic modes, so a harmonic drives one whirl direction of a split pair.

:func:`driven_pairs` is what :func:`~planet_gear_ros.core.revision.operation.analyse`
hands :func:`~planet_gear_ros.core.operation.resonance.critical_speeds` and
:class:`~planet_gear_ros.core.operation.resonance.MarginTable` in place of
the phasing rule: the margins, the critical speed tables, the Campbell data
and the tolerance analysis all follow it.
"""

import dataclasses

import numpy as np

from planet_gear_ros.core.forced.excitation import mesh_phases, MeshExcitation
from planet_gear_ros.core.forced.participation import mode_shares
from planet_gear_ros.core.modal.at_speed import spectrum_at_speed, speed_problem
from planet_gear_ros.core.modal.free_response import EXCITED_FRACTION
from planet_gear_ros.core.operation.gearing import Gearing

#: Why a pair is not driven, as the critical speed tables say it.
NOT_DRIVEN = {'phasing': 'phasing', 'mesh': 'mesh geometry'}


@dataclasses.dataclass(frozen=True)
class DrivenPairs:
    """
    Which (harmonic, mode) pairs the meshes drive, per row of a speed grid.

    Called like :meth:`Phasing.excited <planet_gear_ros.core.operation.gearing.Phasing.excited>`
    (``excited(harmonic, wave_numbers)``), but decided by the mode shapes:
    ``wave_numbers`` (rows, n) or (n,) only gives the shape of the answer,
    which must be that of the grid's modes.

    Attributes
    ----------
    harmonics : tuple of int
        Mesh harmonics l, 1..K.
    share : ndarray, shape (K, rows, n)
        Participation: the larger of the sun meshes' and the ring meshes'
        share (unit TE) on each mode's cluster members of its wave number,
        0..1.
    phasing : Phasing
        The rule that explains the zeros of whole classes.

    """

    harmonics: tuple
    share: np.ndarray
    phasing: object

    def _row(self, array, harmonic, wave_numbers):
        return array[self.harmonics.index(int(harmonic))].reshape(np.shape(wave_numbers))

    def excited(self, harmonic, wave_numbers):
        """Return bool like ``wave_numbers``: the meshes drive the mode at ``harmonic``."""
        return self._row(self.share > EXCITED_FRACTION, harmonic, wave_numbers)

    def participation(self, harmonic, wave_numbers):
        """Return the participation share (0..1) like ``wave_numbers`` at ``harmonic``."""
        return self._row(self.share, harmonic, wave_numbers)

    def reason(self, harmonic, wave_number):
        """Return why a pair that is not driven is not: ``'phasing'`` or ``'mesh'``."""
        return 'mesh' if bool(self.phasing.excited(harmonic, wave_number)) else 'phasing'


def _group_sums(spectrum, squares):
    """
    Return Σ of ``squares`` (rows, n) over each mode's group, per mode.

    A group is a cluster's modes of one wave number (the whole cluster where
    one is unknown). The modes are sorted by group and each run summed in
    mode order by one ``np.add.reduceat``, as a sum per group would.
    """
    waves = np.asarray(spectrum.wave_numbers)
    n = len(waves)
    cluster = np.full(n, -1)
    for index, member in enumerate(spectrum.clusters):
        cluster[member.start:member.start + member.multiplicity] = index
    inside = np.flatnonzero(cluster >= 0)
    # Per cluster: True where every member has a wave number (then split by it).
    known = np.ones(len(spectrum.clusters), bool)
    np.logical_and.at(known, cluster[inside], waves[inside] >= 0)
    key = cluster[inside] * (n + 2) + np.where(known[cluster[inside]], waves[inside] + 1, 0)
    rank = np.argsort(key, kind='stable')
    order = inside[rank]
    starts = np.flatnonzero(np.diff(key[rank], prepend=-1))
    sums = np.zeros(squares.shape)
    if len(order):
        sums[:, order] = np.repeat(np.add.reduceat(squares[:, order], starts, axis=1),
                                   np.diff(starts, append=len(order)), axis=1)
    return sums


def unit_excitation(parameters):
    """
    Return the :class:`~.excitation.MeshExcitation` of a unit TE at every mesh, one mesh at a time.

    Rows 0..K-1 are harmonics 1..K of the sun meshes alone, rows K..2K-1 those
    of the ring meshes alone (their phases of :func:`~.excitation.mesh_phases`),
    so that one :func:`~.participation.participation` gives both.
    """
    form = parameters.formulation
    meshes = form.mesh_deflections(parameters)
    harmonics = np.arange(1, parameters.mesh_harmonics + 1)
    sun, ring = mesh_phases(Gearing.from_values(parameters), form.angles_rad(parameters),
                            harmonics, parameters.ring_mesh_phase)
    count, k = len(meshes.sun), len(harmonics)
    forces = np.zeros((2 * k, 2, meshes.sun.shape[1]), complex)
    forces[:k, 0] = (meshes.sun_stiffness * np.exp(1j * sun)) @ meshes.sun
    forces[k:, 1] = (meshes.ring_stiffness * np.exp(1j * ring)) @ meshes.ring
    directions = np.concatenate([meshes.sun, meshes.ring]).astype(float)
    stiffness = np.concatenate([meshes.sun_stiffness, meshes.ring_stiffness]).astype(float)
    te = np.concatenate([np.exp(1j * sun), np.exp(1j * ring)], axis=1)
    labels = tuple(f'{mesh} {n + 1}' for mesh in ('sun', 'ring') for n in range(count))
    return MeshExcitation(np.concatenate([harmonics, harmonics]), labels, directions,
                          stiffness, np.concatenate([te, te]), forces, np.zeros(2 * count))


def _mesh_shares(spectrum, excitation, gyroscopic=None):
    """
    Per harmonic and mode, the larger share of the sun meshes alone and the ring meshes alone.

    The share of a mode is that of its cluster's modes of the same wave number
    (the projection onto that symmetry subspace of the eigenspace, which does
    not depend on the basis the solver chose): a cluster of coincident
    frequencies may hold modes of several wave numbers (the paper's 1779 Hz
    one), and a harmonic can drive one of them and not the others.
    """
    share = mode_shares(spectrum, excitation, gyroscopic)[1]             # (2K, n)
    per_mode = np.sqrt(_group_sums(spectrum, share ** 2))
    half = len(per_mode) // 2
    return np.maximum(per_mode[:half], per_mode[half:])


def driven_pairs(parameters, spectrum, phasing, carrier_speeds=None):
    """
    Return the :class:`DrivenPairs` of harmonics 1..``mesh_harmonics``.

    Parameters
    ----------
    parameters : Parameters
        Any formulation.
    spectrum : Spectrum
        Its spectrum at rest.
    phasing : Phasing
        The explanation of the zeros.
    carrier_speeds : array_like, shape (S,), optional
        Ω_c in rad/s of the rows of a speed-dependent spectrum (one row of
        gyroscopic modes each); None: one row, the modes at rest.

    """
    harmonics = tuple(range(1, parameters.mesh_harmonics + 1))
    excitation = unit_excitation(parameters)
    if carrier_speeds is None:
        share = _mesh_shares(spectrum, excitation)[:, None, :]
    else:
        problem = speed_problem(parameters)
        gyroscopic = parameters.formulation.gyroscopic(parameters)
        share = np.stack([_mesh_shares(spectrum_at_speed(parameters, speed, problem),
                                       excitation, gyroscopic)
                          for speed in np.asarray(carrier_speeds, dtype=float)], axis=1)
    return DrivenPairs(harmonics, share, phasing)
