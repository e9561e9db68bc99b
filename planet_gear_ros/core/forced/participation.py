# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Which modes the meshes drive: the modal force of each harmonic on every mode.

At rest, with mass-normalised modes φ_j, the modal force of harmonic l is
φ_jᵀ F_l; the share s_lj = |φ_jᵀ F_l| / ‖M^-½ F_l‖ is the part of the force
(in the mass norm) on mode j, and over all modes, rigid ones included,
Σ_j s_lj² = 1 (Parseval). Per cluster of equal frequencies the share is the
norm of the projection of M^-½ F_l onto its eigenspace, sqrt(Σ_{j ∈ c} s_lj²):
it does not depend on the basis the solver chose within the cluster. A
(harmonic, cluster) pair is *driven* where its share exceeds
EXCITED_FRACTION (rounding is ~1e-16): phasing (l z_s ≡ ±k mod N) explains
the zeros of whole classes, the mesh geometry those of modes the mesh
springs do not see (the paper's in-phase radial planet mode at 1779 Hz).

At carrier speed the modes φ of the gyroscopic system (φᴴ M φ = 1, forward
and backward whirl split) respond to Re(F e^{i w t}) through φ_jᴴ F / a_j,
a_j = φ_jᴴ (2 i ω_j M + Ω_c G) φ_j (left and right eigenvectors coincide
for λ = i ω): the share is 2 ω_j |φ_jᴴ F| / |a_j| / ‖M^-½ F‖, which is the
share at rest when Ω_c = 0. A travelling wave of force drives one whirl
direction of a split pair and not the other.
"""

import dataclasses

import numpy as np

from planet_gear_ros.core.modal.free_response import EXCITED_FRACTION


@dataclasses.dataclass(frozen=True)
class Participation:
    """
    Modal participation of the TE harmonics.

    Attributes
    ----------
    carrier_speed : float
        Ω_c in rad/s of the modes (0: at rest).
    harmonics : ndarray of int, shape (K,)
    frequencies_hz : ndarray, shape (n,)
    classes : tuple of str
    wave_numbers : ndarray of int, shape (n,)
    modal_force : ndarray of complex, shape (K, 2, n)
        φᴴ F of the sun meshes ([:, 0]) and the ring meshes ([:, 1]), in
        N kg^-½.
    share : ndarray, shape (K, n)
        s_lj of the total force.
    clusters : tuple of Cluster
    cluster_share : ndarray, shape (K, C)
    driven : ndarray of bool, shape (K, C)
        cluster_share > EXCITED_FRACTION.

    """

    carrier_speed: float
    harmonics: np.ndarray
    frequencies_hz: np.ndarray
    classes: tuple
    wave_numbers: np.ndarray
    modal_force: np.ndarray
    share: np.ndarray
    clusters: tuple
    cluster_share: np.ndarray
    driven: np.ndarray

    def mode_driven(self):
        """Return bool (K, n): the mode's cluster is driven by harmonic l."""
        result = np.zeros(self.share.shape, dtype=bool)
        for c, cluster in enumerate(self.clusters):
            result[:, cluster.indices] = self.driven[:, c][:, None]
        return result

    def to_dict(self):
        """JSON-ready: per harmonic the driven clusters and their shares."""
        return {
            'carrier_speed_rad_s': self.carrier_speed,
            'excited_fraction': EXCITED_FRACTION,
            'harmonics': [{
                'harmonic': int(harmonic),
                'clusters': [{'modes': [i + 1 for i in cluster.indices],
                              'frequency_hz': cluster.frequency_hz,
                              'classes': list(cluster.classes),
                              'share': float(self.cluster_share[k, c]),
                              'driven': bool(self.driven[k, c])}
                             for c, cluster in enumerate(self.clusters)],
            } for k, harmonic in enumerate(self.harmonics)],
        }


def participation(spectrum, excitation, gyroscopic=None):
    """
    Return the :class:`Participation` of ``excitation`` on the modes of ``spectrum``.

    Parameters
    ----------
    spectrum : Spectrum or SpeedSpectrum
        Modes at rest (real) or at carrier speed (complex, with
        ``carrier_speed``).
    excitation : MeshExcitation
        The TE forces (:func:`~.excitation.mesh_excitation`).
    gyroscopic : ndarray, shape (n, n), optional
        G per rad/s, needed for a spectrum at a carrier speed other than 0.

    """
    modal, share = mode_shares(spectrum, excitation, gyroscopic)
    cluster_share = np.stack([np.sqrt((share[:, c.indices] ** 2).sum(axis=1))
                              for c in spectrum.clusters], axis=1)
    return Participation(float(spectrum.carrier_speed), excitation.harmonics,
                         spectrum.frequencies_hz, spectrum.classes, spectrum.wave_numbers, modal,
                         share, spectrum.clusters, cluster_share,
                         cluster_share > EXCITED_FRACTION)


def mode_shares(spectrum, excitation, gyroscopic=None):
    """
    Return the modal forces φᴴ F (K, 2, n) and the shares s_lj (K, n) of :func:`participation`.

    Without the clusters' shares: what :func:`~.driven.driven_pairs` needs
    at every speed of a grid.
    """
    modes = spectrum.modes
    forces = excitation.forces                                   # (K, 2, n)
    modal = forces @ modes.conj()                                # φᴴ F
    total = modal.sum(axis=1)
    norm = np.linalg.norm(excitation.total_forces / np.sqrt(spectrum.mass_diagonal), axis=1)
    speed = float(spectrum.carrier_speed)
    scale = np.ones(modes.shape[1])
    if speed:
        omega = np.abs(np.imag(spectrum.eigenvalues))
        mass = np.einsum('ij,i,ij->j', modes.conj(), spectrum.mass_diagonal, modes).real
        spin = np.einsum('ij,ik,kj->j', modes.conj(), gyroscopic, modes)
        modal_mass = np.abs(2j * omega * mass + speed * spin)
        vibrating = omega > 0
        scale[vibrating] = 2.0 * omega[vibrating] / modal_mass[vibrating]
    with np.errstate(invalid='ignore', divide='ignore'):
        share = np.where(norm[:, None] > 0, np.abs(total) * scale / norm[:, None], 0.0)
    return modal, share
