# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The quadratic eigenproblem at carrier speed, solved per symmetry block.

:class:`SpeedProblem` holds M q'' + Ω G q' + (K - Ω² K_Ω) q = 0 of one
model in mass-weighted coordinates z = M^½ q, split into the blocks of the
formulation's symmetry coordinates (class and cyclic wave number), merged
where a matrix or a rigid motion couples them, with the rigid motions
constrained out (:mod:`~planet_gear_ros.core.modal.at_speed` says why).

Where a block's K̃(Ω) = L Lᴴ is positive definite it is stable for any G
(Thomson-Tait): with w = (Lᴴ z, z') the equation is w' = A w,
A = [[0, Lᴴ], [-L, -Ω G̃]] skew, and the Hermitian i A has real
eigenvalues. Otherwise the first-order form goes to a general
eigensolver; Re λ > STABILITY_TOLERANCE · max|λ| raises
:class:`UnstableAtSpeedError` (divergence or flutter, naming the speed),
else the block is gyroscopically stabilised. A block of the form
[[P, -Q], [Q, P]] (x-like and y-like halves of equally spaced planets) is
solved as the complex P + i Q of half its size. Each Hermitian form goes
to LAPACK's ``zheevd`` directly. A formulation that knows its
blocks in closed form (``Formulation.speed_blocks``) skips the projection
and the search for couplings; the result is the same to rounding.
"""

import functools

import numpy as np

from planet_gear_ros.core.modal.spectrum import UnstableError
from planet_gear_ros.core.units import RPM_PER_RAD_S, TWO_PI

STABILITY_TOLERANCE = 1e-8
#: Couplings between symmetry blocks below this share of a matrix's largest
#: entry are rounding (symmetry makes them 0).
COUPLING_TOLERANCE = 1e-12
#: Layouts kept (one per planet count in practice).
LAYOUT_CACHE_SIZE = 64
_LAYOUTS = {}


class UnstableAtSpeedError(UnstableError):
    """
    The free motion grows at this carrier speed (divergence or flutter).

    A :class:`~planet_gear_ros.core.modal.spectrum.UnstableError`, so whoever
    handles the instability at rest handles this one too.

    Attributes
    ----------
    speed : float
        Carrier speed Ω in rad/s.
    kind : str
        ``'divergence'`` (real λ > 0) or ``'flutter'`` (complex λ, Re λ > 0).
    eigenvalues : ndarray of complex
        Every λ in 1/s with Re λ beyond the tolerance, fastest growth first.
    modes : ndarray of complex, shape (n, k)
        Their modes q.
    dominant_dofs : list of str
        The coordinate that moves most in each of them.
    threshold : float
        STABILITY_TOLERANCE · max|λ| in 1/s, the growth rate they exceed.

    """

    def __init__(self, speed, kind, eigenvalues, modes, dof_labels, threshold):
        self.speed, self.kind = speed, kind
        self.eigenvalues, self.modes, self.threshold = eigenvalues, modes, threshold
        self.dominant_dofs = [dof_labels[i] for i in np.argmax(np.abs(modes), axis=0)]
        worst = eigenvalues[0]
        rate = f'growth rate {worst.real:.4g} 1/s'
        if kind == 'flutter':
            rate += f' at {abs(worst.imag) / TWO_PI:.4g} Hz'
        ValueError.__init__(
            self, f'unstable at carrier speed {speed:.6g} rad/s ({speed * RPM_PER_RAD_S:.6g} '
            f'rpm): {kind}, {rate}, mostly {self.dominant_dofs[0]} ({len(eigenvalues)} '
            f'growing eigenvalue(s), Re λ > {threshold:.3g} 1/s)')


class SpeedProblem:
    """
    The model of one parameter set, prepared for any carrier speed.

    The speed-independent work (weighting, symmetry blocks, the rigid
    constraint) is done once; :meth:`solve` does the rest.

    Parameters
    ----------
    model : Model
        With ``gyroscopic`` and ``centripetal`` (None counts as zero).
    blocks : list, optional
        The formulation's closed-form symmetry blocks
        (``Formulation.speed_blocks``): per block the indices of its
        columns of ``model.symmetry``, its K̃, K̃_Ω and G̃ there, and
        whether they are already the complex halves P + i Q of
        :func:`_complex_structure`. They must equal the projections of the
        model's matrices; without them (or where a rigid motion spans two
        blocks, :func:`within_blocks`) the model's matrices are projected
        and split here. With the blocks, ``model`` may be one built
        without its matrices (``Formulation.model(values, matrices=False)``).
        A hashable ``blocks.layout_key`` says that blocks of that key differ
        in K̃ only (same model symmetry, columns, K̃_Ω, G̃, complex form):
        the rest of the preparation is then reused.

    """

    def __init__(self, model, blocks=None):
        self.model = model
        self.scale = 1.0 / np.sqrt(model.mass_diagonal)
        self.rigid = model.rigid_motions
        # What depends on the blocks' structure alone is shared by every
        # problem with the same layout key (no rigid motion to constrain).
        key = None if self.rigid.shape[1] else getattr(blocks, 'layout_key', None)
        if key is not None and any(block[4] is None for block in blocks):
            key = None   # their complex form is yet to be found
        layout = _LAYOUTS.get(key)
        if layout is None:
            layout = self._layout(model, blocks)
            if key is not None:
                if len(_LAYOUTS) >= LAYOUT_CACHE_SIZE:
                    _LAYOUTS.clear()
                _LAYOUTS[key] = layout
        else:
            layout = ([(b[0], own[1], *b[2:]) for b, own in zip(layout[0], blocks)],
                      *layout[1:])
        self.blocks, self._gyroscopic, self._codes, self._complex_map, self._offsets = layout

    def _layout(self, model, blocks):
        """Return the prepared blocks, their -i G̃, labels, complex maps and columns."""
        basis, classes, waves = model.symmetry
        rigid = basis.T @ (self.rigid / self.scale[:, None])
        if blocks is None or not _within_blocks(rigid, [block[0] for block in blocks]):
            if model.stiffness is None:
                raise ValueError('model: built without its matrices, but the closed-form '
                                 'blocks do not apply (a rigid motion spans two of them)')
            blocks = _general_blocks(model, self.scale, rigid)
        # Per block: its free coordinates in z, K̃, K̃_Ω, G̃ there, its (class,
        # wave number) and whether it was reduced to half its size.
        prepared = [_prepared(basis[:, columns], local, rigid[columns],
                              _label(classes[columns], waves[columns]), structured)
                    for columns, *local, structured in blocks]
        # -i G̃ of each block: i A's lower right, per unit speed.
        gyroscopic = [-1j * block[3] for block in prepared]
        # Labels of the eigenvalues in block order: n of a real block, 2 n in complex halves.
        counts = [self.rigid.shape[1]] + [len(b[1]) * (1 + b[5]) for b in prepared]
        codes = np.repeat(np.array([(-2, -1)] + [b[4] for b in prepared]), counts, axis=0)
        # Columns of each block's eigenvalues in the whole problem's, before sorting.
        bounds = np.cumsum(counts).tolist()
        offsets = [slice(start, stop) for start, stop in zip(bounds, bounds[1:])]
        # z = free @ (ŵ, -i ŵ) / √2 for a block in complex halves, else free @ ŵ (complex, so
        # that the product needs no cast).
        complex_map = [(free[:, :len(free.T) // 2] - 1j * free[:, len(free.T) // 2:])
                       / np.sqrt(2.0) if structured else free.astype(complex)
                       for free, *_, structured in prepared]
        for array in [codes] + gyroscopic + complex_map:
            array.flags.writeable = False
        return prepared, gyroscopic, codes, complex_map, offsets

    def solve(self, speed, modes=True):
        """
        Return λ (ascending ω), the z-modes (unnormalised; or None) and the labels of each.

        Labels, shape (n, 2): the index into CLASSES and the cyclic wave
        number of each eigenvalue's block, -1 where the block has none
        (merged blocks); (-2, -1) for the constrained rigid motions.

        Raises
        ------
        UnstableAtSpeedError
            If a block grows at ``speed``.

        """
        n = len(self.scale)
        # ±ω per column (μ of i A for the definite blocks); λ = i |ω| at the end.
        omegas = np.zeros(n)
        z = np.empty((n, n), complex) if modes else None
        if modes and self.rigid.shape[1]:
            z[:, :self.rigid.shape[1]] = self.rigid / self.scale[:, None]
        # scipy.linalg costs ~0.3 s to import: only a solve at speed needs it.
        from scipy.linalg import lapack
        unstable = []
        squared = speed * speed
        for index, (free, stiffness, centripetal, g_tilde, _, structured) in enumerate(
                self.blocks):
            size = len(stiffness)
            if not size:
                continue
            k_speed = stiffness - squared * centripetal
            lower, info = (lapack.zpotrf if structured else lapack.dpotrf)(
                k_speed, lower=1, clean=1)
            if info:
                lam, local, stable = _solve_general(k_speed, speed * g_tilde, structured)
                if stable:
                    self._store(index, lam, free @ local if modes else None, omegas, z)
                else:
                    unstable.append((lam, free @ local))
                continue
            # i A is Hermitian; its eigenvalue μ belongs to λ = -i μ. Upper right: i Lᴴ.
            hermitian = np.zeros((2 * size, 2 * size), complex)
            corner = hermitian[:size, size:]
            if structured:
                corner.real = lower.imag.T
            corner.imag = lower.real.T
            np.multiply(self._gyroscopic[index], speed, out=hermitian[size:, size:])
            # LAPACK directly, one block at a time: numpy's eigh wrapper costs about as
            # much as a 6x6 block.
            mu, states, info = lapack.zheevd(hermitian, compute_v=int(modes), lower=0,
                                             overwrite_a=1)
            if info:
                raise np.linalg.LinAlgError(f'zheevd did not converge (info {info})')
            # A real block's eigenvalues come in conjugate pairs: keep λ = +i ω.
            keep = slice(None) if structured else slice(0, size)
            columns = self._offsets[index]
            omegas[columns] = mu[keep]
            if not modes:
                continue
            # The lower half of w is z' = λ z: the mode, scaled by λ (modes are unnormalised).
            block = z[:, columns]
            np.matmul(self._complex_map[index], states[size:, keep], out=block)
            if structured:
                # ŵ is the mode (ŵ, -i ŵ) / √2 of the real block; where Im λ < 0 its
                # conjugate has +i |Im λ| (μ > 0; no μ is 0 in a definite block).
                block.imag *= np.sign(-mu)
        if unstable:
            raise _instability(speed, unstable, self.scale, self.model.dof_labels)
        omega = np.abs(omegas)
        order = np.argsort(omega, kind='stable')
        # np.take keeps the modes C-contiguous (z[:, order] would not).
        return (1j * omega[order], np.take(z, order, axis=1) if modes else None,
                self._codes[order])

    def frequencies_hz(self, speed):
        """
        Return the natural frequencies |Im λ| / 2π in Hz (n,) at carrier speed Ω, ascending.

        Those of :meth:`solve`, without modes or labels: what refining a root
        on the model asks of many speeds. NaN where a block is unstable.
        """
        try:
            lam = self.solve(speed, modes=False)[0]
        except UnstableAtSpeedError:
            return np.full(len(self.scale), np.nan)
        return lam.imag / TWO_PI

    def _store(self, index, lam, modes, omegas, z):
        """Write block ``index``'s ω = Im λ and z-modes into its columns of the whole problem."""
        columns = self._offsets[index]
        omegas[columns] = lam.imag
        if modes is not None:
            z[:, columns] = modes


def _label(kind, wave):
    """(class, wave number) of a block, -1 for either where its columns differ."""
    kind, wave = kind.tolist(), wave.tolist()
    return (kind[0] if kind.count(kind[0]) == len(kind) else -1,
            wave[0] if wave.count(wave[0]) == len(wave) else -1)


def within_blocks(model, blocks):
    """
    Return True if ``blocks`` (``Formulation.speed_blocks``) can be used for ``model``.

    They can unless a rigid motion spans two of them (the solver then
    projects the model's matrices).
    """
    if blocks is None:
        return False
    if not model.rigid_motions.shape[1]:
        return True
    rigid = model.symmetry[0].T @ (model.rigid_motions * np.sqrt(model.mass_diagonal)[:, None])
    return _within_blocks(rigid, [block[0] for block in blocks])


def _within_blocks(rigid, columns):
    """Return True if every rigid motion (rows: symmetry coordinates) lies in one block."""
    if not rigid.shape[1]:
        return True
    shares = np.stack([np.linalg.norm(rigid[c], axis=0) for c in columns])
    return bool(np.all(np.sum(shares > COUPLING_TOLERANCE, axis=0) == 1))


def _general_blocks(model, scale, rigid):
    """Project M^-½ (K, K_Ω, G) M^-½ onto the symmetry coordinates and split them."""
    basis, classes, waves = model.symmetry
    outer = scale[:, None] * scale[None, :]
    zero = np.zeros((len(scale),) * 2)
    weighted = [basis.T @ ((zero if m is None else m) * outer) @ basis
                for m in (model.stiffness, model.centripetal, model.gyroscopic)]
    blocks = _blocks(classes * 1000 + waves, weighted + [rigid @ rigid.T])
    return [(block, *[matrix[np.ix_(block, block)] for matrix in weighted], None)
            for block in blocks]


def _prepared(coordinates, local, inside, label, structured):
    """
    Constrain a block's rigid motions out and reduce it to half its size where it can.

    ``structured``: True if ``local`` are complex halves already, None to
    find out (:func:`_complex_structure`).
    """
    if inside.shape[1]:
        inside = inside[:, np.linalg.norm(inside, axis=0) > 0.5]
    if inside.shape[1]:
        if structured:
            local = [np.block([[m.real, -m.imag], [m.imag, m.real]]) for m in local]
        free = np.linalg.qr(np.column_stack([inside, np.eye(len(coordinates.T))]))[0][
            :, inside.shape[1]:]
        local = [free.T @ matrix @ free for matrix in local]
        coordinates, structured = coordinates @ free, None
    if structured is None:
        structured = len(local[0]) % 2 == 0 and _complex_structure(local)
        if structured:
            half = len(local[0]) // 2
            local = [m[:half, :half] + 1j * m[half:, :half] for m in local]
    return (coordinates, *local, label, bool(structured))


def _complex_structure(matrices):
    """
    Return True if every matrix is [[P, -Q], [Q, P]] (to rounding): P + i Q on x + i y.

    Equally spaced planets give the translational block this form (x-like
    and y-like halves); solving P + i Q instead halves the problem. A mode
    ŵ of the complex problem is the mode (ŵ, -i ŵ) of the real one.
    """
    stack = np.stack(matrices)
    half = stack.shape[1] // 2
    top, bottom = stack[:, :half], stack[:, half:]
    misfit = np.maximum(np.abs(top[:, :, :half] - bottom[:, :, half:]).max(axis=(1, 2)),
                        np.abs(top[:, :, half:] + bottom[:, :, :half]).max(axis=(1, 2)))
    return bool(np.all(misfit <= COUPLING_TOLERANCE * np.abs(stack).max(axis=(1, 2))))


def _blocks(groups, matrices):
    """Index arrays of the symmetry groups, merged wherever a matrix couples them."""
    strong = np.zeros((len(groups),) * 2, bool)
    for matrix in matrices:
        strong |= np.abs(matrix) > COUPLING_TOLERANCE * np.abs(matrix).max(initial=0.0)
    return _merged(groups.tobytes(), np.packbits(strong).tobytes(), len(groups))


@functools.lru_cache(maxsize=256)
def _merged(groups, strong, size):
    """Blocks of :func:`_blocks` from the packed groups and coupling pattern (cached)."""
    strong = np.unpackbits(np.frombuffer(strong, np.uint8), count=size * size).reshape(
        size, size).astype(bool)
    labels = np.unique(np.frombuffer(groups, int), return_inverse=True)[1]
    while True:
        onehot = np.eye(labels.max() + 1)[labels]
        coupled = (onehot.T @ strong @ onehot + np.eye(onehot.shape[1])) > 0
        merged = np.unique(np.argmax(coupled | coupled.T, axis=1)[labels],
                           return_inverse=True)[1]
        if np.array_equal(merged, labels):
            return tuple(np.flatnonzero(labels == label) for label in range(labels.max() + 1))
        labels = merged


def _solve_general(k_speed, g_speed, structured):
    """
    λ, modes in block coordinates and True for a stable block that is not positive definite.

    For an unstable block: every λ of its first-order form, their modes, False.
    """
    size = len(k_speed)
    # Scaled so that both halves of the state have the same units (1/s).
    unit = np.sqrt(np.max(np.abs(np.linalg.eigvalsh(k_speed)))) or 1.0
    state = np.zeros((2 * size, 2 * size), k_speed.dtype)
    state[:size, size:] = unit * np.eye(size)
    state[size:, :size] = -k_speed / unit
    state[size:, size:] = -g_speed
    lam, vectors = np.linalg.eig(state)
    if np.any(lam.real > STABILITY_TOLERANCE * np.abs(lam).max()):
        if structured:
            full = np.concatenate([vectors[:size], -1j * vectors[:size]])
            return np.concatenate([lam, lam.conj()]), np.hstack([full, full.conj()]), False
        return lam, vectors[:size], False
    chosen = slice(None) if structured else np.argsort(lam.imag)[size:]
    return (*_physical(lam[chosen], vectors[:size, chosen], structured), True)


def _physical(lam, z, structured):
    """
    Return i |Im λ| and the modes of the real block.

    For a complex block, ŵ becomes (ŵ, -i ŵ) / √2, conjugated where Im λ < 0
    (the conjugate mode has +i |Im λ|).
    """
    if not structured:
        return 1j * np.abs(lam.imag), z
    full = np.concatenate([z, -1j * z]) / np.sqrt(2.0)
    backward = lam.imag < 0
    full[:, backward] = full[:, backward].conj()
    return 1j * np.abs(lam.imag), full


def _instability(speed, unstable, scale, labels):
    """Build the error from the λ and z-modes of the unstable blocks."""
    lam = np.concatenate([values for values, _ in unstable])
    modes = np.concatenate([vectors for _, vectors in unstable], axis=1) * scale[:, None]
    threshold = STABILITY_TOLERANCE * np.abs(lam).max()
    growing = np.flatnonzero(lam.real > threshold)
    growing = growing[np.argsort(-lam.real[growing], kind='stable')]
    kind = 'divergence' if abs(lam[growing[0]].imag) <= threshold else 'flutter'
    return UnstableAtSpeedError(speed, kind, lam[growing], modes[:, growing], labels, threshold)
