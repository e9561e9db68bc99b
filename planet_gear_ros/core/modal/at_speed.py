# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The spectrum at carrier speed Ω: M q'' + Ω G q' + (K - Ω² K_Ω) q = 0.

For formulations with gyroscopic terms (``Formulation.gyroscopic`` not
None, the Lin & Parker model). In mass-weighted coordinates z = M^½ q the
equation reads z'' + Ω G̃ z' + K̃(Ω) z = 0, K̃(Ω) = M^-½ (K - Ω² K_Ω) M^-½,
G̃ skew. Natural frequencies are |Im λ| / 2π of the eigenvalues λ = i ω,
modes complex: q(t) = Re(φ e^{λ t}).

**Rigid motions are constrained out.** The formulation's rigid motions
(``Formulation.rigid_motions``, e.g. the free rotation of the 1999 example
with k_su = k_cu = 0) are removed from the problem: z is kept orthogonal to
them in the mass norm, and they are reported first, at exactly 0 Hz, of
class ``'rigid'`` (``SpeedSpectrum.rigid_count`` of them, JSON
``rigid_modes_removed``). They must be: linearised about the steady
rotation, a rigid rotation r feels -Ω² K_Ω but no spring, so it becomes a
real, divergent pair
λ = ±Ω sqrt(rᵀ K_Ω r / rᵀ M r) (0.42 Ω for the N = 3 example) — the linear
model lacks the steady centrifugal preload of the planet bearings that
balances it in the real gearbox, so this is an artefact, not a vibration
instability. A free translation would appear at |λ| = Ω (the frame turning
past a body at rest) and is removed the same way.

The constraint changes the rest of the spectrum too: the rigid motion is
coupled to the elastic ones through G and K_Ω, so the constrained spectrum
is not the one of the papers' full equation (which keeps the divergent
pair): 1.5 % apart at Ω = 3000 rad/s for N = 4 in the 1999 example.
:func:`unconstrained_frequencies` (CLI ``spectrum --unconstrained``) solves
the papers' equation as printed, the divergent pair included.

**Stability.** Per symmetry block (:mod:`.speed_problem`): positive
definite K̃(Ω) is stable for any G (Thomson-Tait); otherwise divergence or
flutter raises :class:`UnstableAtSpeedError`, naming the speed, unless the
gyroscopic terms stabilise the block.

**Modes.** φᴴ M φ = 1. Each cluster (the rule of ``modes.cluster_runs``
on ω²) gets a basis that does not depend on LAPACK's choice, as at rest:
its eigenprojector applied to the symmetry coordinates in order, so each
mode's component along its probe is real and positive.
"""

import dataclasses

import numpy as np

from planet_gear_ros.core.formulations import CLASSES
from planet_gear_ros.core.modal.batch import frequencies
from planet_gear_ros.core.modal.modes import (BaseSpectrum, Cluster, cluster_basis, cluster_runs,
                                              mode_wave_numbers, PURE_CLASS_FRACTION,
                                              symmetry_shares)
from planet_gear_ros.core.modal.speed_problem import (SpeedProblem, STABILITY_TOLERANCE,
                                                      UnstableAtSpeedError, within_blocks)
from planet_gear_ros.core.units import TWO_PI

_CLASS_NAMES = np.array(CLASSES + ('mixed', 'rigid'))

__all__ = ['SpeedSpectrum', 'carrier_speed', 'frequencies_at_speed', 'spectrum_at_speed',
           'speed_problem', 'unconstrained_frequencies']


@dataclasses.dataclass(frozen=True)
class SpeedSpectrum(BaseSpectrum):
    """
    Spectrum at one carrier speed (the fields of :class:`~.modes.BaseSpectrum`, and two more).

    ``frequencies_hz`` are |Im λ| / 2π, the constrained rigid motions first,
    at 0; ``eigenvalues`` λ = i ω in 1/s (ω ≥ 0; at rest,
    ``Spectrum.eigenvalues`` holds ω² instead); ``modes`` complex φ,
    q(t) = Re(φ e^{λ t}), φᴴ M φ = 1; ``classes`` also ``'rigid'`` for the
    constrained rigid motions (the first ``rigid_count``).

    Attributes
    ----------
    carrier_speed : float
        Ω in rad/s.
    rigid_count : int
        Number of rigid motions constrained out (reported at 0 Hz).

    """

    carrier_speed: float
    rigid_count: int

    def to_dict(self):
        """JSON-ready summary: carrier speed, frequencies, clusters and DOF labels."""
        return {'carrier_speed': self.carrier_speed, **BaseSpectrum.to_dict(self),
                'rigid_modes_removed': self.rigid_count}

    def mode_parts(self):
        """Return the modes as real numbers, shape (n, n, 2): [dof, mode, (real, imaginary)]."""
        return np.stack([self.modes.real, self.modes.imag], axis=-1)


def speed_problem(parameters):
    """Return the :class:`SpeedProblem` of ``parameters`` (any formulation)."""
    form = parameters.formulation
    blocks = form.speed_blocks(parameters)
    # Closed-form blocks need no K, G, K_Ω: assembling them would cost as much as the blocks.
    if blocks is not None:
        model = form.model(parameters, matrices=False)
        if within_blocks(model, blocks):
            return SpeedProblem(model, blocks)
    return SpeedProblem(form.model(parameters))


def carrier_speed(parameters):
    """Return the carrier speed Ω in rad/s that ``parameters`` set (0 for a fixed carrier)."""
    names = parameters.formulation.speed_parameters
    return float(getattr(parameters, names[0])) if names else 0.0


def spectrum_at_speed(parameters, speed=None, problem=None):
    """
    Natural frequencies and complex modes at a carrier speed.

    Parameters
    ----------
    parameters : Parameters
        Validated parameter set; its formulation should have gyroscopic
        terms (else the result is the spectrum at rest with complex modes).
    speed : float, optional
        Carrier speed Ω in rad/s; default the parameter set's own
        (:func:`carrier_speed`).
    problem : SpeedProblem, optional
        The prepared problem of ``parameters``, to solve many speeds fast.

    Returns
    -------
    SpeedSpectrum

    Raises
    ------
    UnstableAtSpeedError
        Divergence or flutter at this speed.

    """
    speed = carrier_speed(parameters) if speed is None else float(speed)
    problem = problem or speed_problem(parameters)
    model = problem.model
    lam, z, _ = problem.solve(speed)
    omega = lam.imag
    runs = cluster_runs(omega * omega)
    probes, probe_class, probe_wave = model.symmetry
    # Real probes times complex modes as one real product (no complex copy of the probes).
    components = (probes.T @ z.view(float)).view(complex)
    magnitude = np.abs(components)
    # Single modes: the phase that makes the component along the first
    # (within 1e-6) largest probe real and positive, as cluster_basis does;
    # the probes are a full orthonormal basis, so they also give the norm.
    pick = np.argmax(magnitude >= (1 - 1e-6) * magnitude.max(axis=0), axis=0)
    columns = np.arange(len(pick))
    squares = magnitude * magnitude
    norm = np.sqrt(squares.sum(axis=0))
    top = components[pick, columns]
    z *= top.conj() / (magnitude[pick, columns] * norm)
    share = squares / (norm * norm)
    for start, stop in runs:
        if stop - start > 1:
            omega[start:stop] = omega[start:stop].mean()
            z[:, start:stop] = cluster_basis(np.linalg.qr(z[:, start:stop])[0], probes)
            share[:, start:stop] = np.abs(probes.T @ z[:, start:stop]) ** 2
    frequencies_hz = omega / TWO_PI
    fractions, wave_shares = symmetry_shares(share, probe_class, probe_wave)
    best = np.argmax(fractions, axis=1)
    mixed = fractions[columns, best] < PURE_CLASS_FRACTION
    best[mixed] = len(CLASSES)
    # The constrained rigid motions are columns 0..r-1 (0 Hz, sorted first).
    best[:problem.rigid.shape[1]] = len(CLASSES) + 1
    classes = tuple(_CLASS_NAMES[best].tolist())
    # Members of a cluster share their mean frequency already.
    listed = frequencies_hz.tolist()
    clusters = Cluster.of_runs(runs, [listed[start] for start, _ in runs], classes)
    z *= problem.scale[:, None]
    return SpeedSpectrum(frequencies_hz, 1j * omega, z, clusters, classes, fractions,
                         mode_wave_numbers(wave_shares, mixed), model.dof_labels,
                         model.mass_diagonal, carrier_speed=speed,
                         rigid_count=problem.rigid.shape[1])


def frequencies_at_speed(parameters, speeds, classes=False, problem=None):
    """
    Natural frequencies over a grid of carrier speeds, without modes.

    Parameters
    ----------
    parameters : Parameters
        Validated parameter set of any formulation.
    speeds : array_like, shape (S,)
        Carrier speeds Ω in rad/s.
    classes : bool
        Also return the class and wave number of every frequency.
    problem : SpeedProblem, optional
        The prepared problem of ``parameters`` (:func:`speed_problem`), to
        solve speeds of the same parameters without preparing it again.

    Returns
    -------
    frequencies_hz : ndarray, shape (S, n)
        |Im λ| / 2π per speed, ascending; rigid motions 0. A row is NaN where
        the gearbox is unstable at that speed. For a formulation without
        gyroscopic and centripetal terms (the Půst model's fixed carrier)
        the spectrum at rest, repeated.
    class_codes, wave_numbers : ndarray of int, shape (S, n)
        Only with ``classes``: index into CLASSES and cyclic wave number of
        each frequency's symmetry block (-1 where blocks are merged, e.g.
        unequal spacing; class -2 for the rigid motions; -3 and -1 in
        unstable rows). Where frequencies of two blocks coincide, their
        order is the solver's.

    """
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    form = parameters.formulation
    if form.gyroscopic(parameters) is None and form.centripetal(parameters) is None:
        result = np.tile(frequencies(parameters), (len(speeds), 1))
        if not classes:
            return result
        labels = np.tile((problem or speed_problem(parameters)).solve(0.0, modes=False)[2],
                         (len(speeds), 1, 1))
        return result, labels[..., 0], labels[..., 1]
    problem = problem or speed_problem(parameters)
    n = len(problem.model.mass_diagonal)
    result = np.full((len(speeds), n), np.nan)
    labels = np.tile([-3, -1], (len(speeds), n, 1))
    for row, speed in enumerate(speeds):
        try:
            lam, _, labels[row] = problem.solve(speed, modes=False)
        except UnstableAtSpeedError:
            continue
        result[row] = lam.imag / TWO_PI
    return (result, labels[..., 0], labels[..., 1]) if classes else result


def unconstrained_frequencies(parameters, speed=None):
    """
    Solve the papers' equation at carrier speed, its rigid motions kept (not constrained out).

    M q'' + Ω G q' + (K - Ω² K_Ω) q = 0 of the whole model in first-order
    form, one dense eigensolve. A rigid motion turns into a real pair
    λ = ±a (a ≈ Ω sqrt(rᵀ K_Ω r / rᵀ M r) for small Ω), reported as a
    0 Hz frequency and its a; its coupling to the elastic modes through G
    and K_Ω stays in, so the other frequencies are the papers' (they differ
    from :func:`spectrum_at_speed`'s where a block holds a rigid motion:
    1.5 % at Ω = 3000 rad/s for N = 4 in the 1999 example).

    Parameters
    ----------
    parameters : Parameters
        Validated parameter set.
    speed : float, optional
        Carrier speed Ω in rad/s; default the parameter set's own.

    Returns
    -------
    frequencies_hz : ndarray, shape (n,)
        |Im λ| / 2π, one per pair, ascending; 0 for each real pair.
    real_eigenvalues : ndarray, shape (r,)
        a > 0 of each real pair ±a in 1/s (0 at rest), descending.

    Raises
    ------
    UnstableAtSpeedError
        For flutter (a complex λ with Re λ > 0).

    """
    speed = carrier_speed(parameters) if speed is None else float(speed)
    model = parameters.formulation.model(parameters)
    mass = model.mass_diagonal
    n = len(mass)
    zero = np.zeros((n, n))
    stiffness = model.stiffness - speed * speed * (
        zero if model.centripetal is None else model.centripetal)
    damping = speed * (zero if model.gyroscopic is None else model.gyroscopic)
    state = np.block([[zero, np.eye(n)], [-stiffness / mass[:, None], -damping / mass[:, None]]])
    lam, vectors = np.linalg.eig(state)
    threshold = STABILITY_TOLERANCE * np.abs(lam).max()
    real = np.abs(lam.imag) <= threshold
    growing = np.flatnonzero(~real & (lam.real > threshold))
    if len(growing):
        growing = growing[np.argsort(-lam.real[growing], kind='stable')]
        raise UnstableAtSpeedError(speed, 'flutter', lam[growing], vectors[:n, growing],
                                   model.dof_labels, threshold)
    pairs = int(real.sum()) // 2
    frequencies = np.concatenate([np.zeros(pairs), np.sort(lam.imag[lam.imag > threshold])])
    rates = np.sort(np.abs(lam.real[real]))[::-1][:pairs]
    return frequencies / TWO_PI, rates
