# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Free-vibration responses by modal superposition, in closed form.

With mass-normalised modes Φ and modal damping ratio ζ for every mode, the
system M q'' + C q' + K q = 0 with C = M Φ diag(2 ζ ω_j) Φᵀ M decouples into
η_j'' + 2 ζ ω_j η_j' + ω_j² η_j = 0, q = Φ η, whose solution is

    η_j(t) = e^{-ζ ω_j t} (η_j(0) cos ω_dj t + (η_j'(0) + ζ ω_j η_j(0)) / ω_dj sin ω_dj t)

with ω_dj = ω_j sqrt(1 - ζ²). The rigid rotation (ω = 0) is removed from the
initial conditions: the response is the vibration superposed on the steady
rotation of the gear train, as in the paper, and nothing drifts.

Responses are generated in chunks of at most ``chunk_samples`` samples, so
memory stays bounded whatever the duration: the damped phasor of each mode
over one chunk is computed once and advanced chunk by chunk by one complex
factor per mode.
"""

import dataclasses
import re

import numpy as np

from planet_gear_ros.core.schema import ParameterError

DECAY_TIMES = 5.0
PERIODS_UNDAMPED = 20.0
SAMPLES_PER_PERIOD = 20.0
CHUNK_SAMPLES = 16384
MODE_AMPLITUDE = 1e-5
MAX_RESPONSE_SAMPLES = 20_000_000
NEGLIGIBLE = 1e-100
#: A mode counts as excited when its amplitude exceeds this share of the
#: largest one (below it is the rounding of the mode shapes, ~1e-16).
EXCITED_FRACTION = 1e-9


@dataclasses.dataclass(frozen=True)
class Excitation:
    """
    Initial conditions of a free vibration.

    Use :meth:`impulse`, :meth:`mode` or :meth:`all_modes`.

    Attributes
    ----------
    kind : str
        ``'impulse'``, ``'mode'`` or ``'all_modes'``.
    target : str or int or None
        DOF label (impulse) or mode index (mode).
    amplitude : float
        Initial velocity in m/s or rad/s (impulse), or initial modal
        coordinate η(0) in kg^½·m (modes).

    """

    kind: str
    target: object = None
    amplitude: float = 1.0

    @classmethod
    def impulse(cls, dof, amplitude=1.0):
        """Give the DOF labelled ``dof`` an initial velocity (m/s or rad/s)."""
        return cls('impulse', dof, amplitude)

    @classmethod
    def mode(cls, index, amplitude=1.0):
        """Displace mode ``index`` only: η(0) = amplitude."""
        return cls('mode', int(index), amplitude)

    @classmethod
    def all_modes(cls, amplitude=1.0):
        """Displace every vibrating mode: η(0) = amplitude."""
        return cls('all_modes', None, amplitude)

    def modal_initial_conditions(self, spectrum):
        """Modal η(0), η'(0) of this excitation, rigid modes zeroed."""
        n = len(spectrum.frequencies_hz)
        eta0, deta0 = np.zeros(n), np.zeros(n)
        if self.kind == 'impulse':
            if self.target not in spectrum.dof_labels:
                raise ParameterError('excitation', f'impulse DOF must be one of '
                                     f'{", ".join(spectrum.dof_labels)}', self.target)
            velocity = np.zeros(n)
            velocity[spectrum.dof_labels.index(self.target)] = self.amplitude
            deta0 = spectrum.modes.T @ (spectrum.mass_diagonal * velocity)
        elif self.kind == 'mode':
            if not 0 <= self.target < n:
                raise ParameterError('excitation', f'mode index must lie in [0, {n - 1}]',
                                     self.target)
            eta0[self.target] = self.amplitude
        elif self.kind == 'all_modes':
            eta0[:] = self.amplitude
        else:
            raise ParameterError('excitation', 'kind must be impulse, mode or all_modes',
                                 self.kind)
        rigid = spectrum.eigenvalues == 0.0
        eta0[rigid] = 0.0
        deta0[rigid] = 0.0
        return eta0, deta0


@dataclasses.dataclass(frozen=True)
class ResponseChunk:
    """
    A stretch of a simulated response.

    Attributes
    ----------
    time_s : ndarray, shape (T,)
        Simulated time in s.
    modal : ndarray, shape (T, n)
        Modal coordinates η_j(t) in kg^½·m.
    physical : ndarray, shape (T, n)
        Physical coordinates q(t) = Φ η(t) in m and rad (eq. 5 order).

    """

    time_s: np.ndarray
    modal: np.ndarray
    physical: np.ndarray


def automatic_duration_s(spectrum, damping_ratio):
    """
    Return the automatic response length in s, before any clamping.

    DECAY_TIMES (5) decay times 1 / (ζ ω) of the lowest vibrating mode, or
    PERIODS_UNDAMPED (20) of its periods when ζ = 0; inf for ζ ~ 1e-300.

    Raises
    ------
    ParameterError
        Naming ``response_duration_s`` when nothing vibrates.

    """
    vibrating = spectrum.frequencies_hz[spectrum.frequencies_hz > 0]
    if not len(vibrating):
        raise ParameterError('response_duration_s', 'needs at least one vibrating mode')
    lowest = 2 * np.pi * vibrating[0]
    with np.errstate(over='ignore', divide='ignore'):
        return float(DECAY_TIMES / (damping_ratio * lowest) if damping_ratio > 0
                     else PERIODS_UNDAMPED * 2 * np.pi / lowest)


def sampling(spectrum, damping_ratio, sample_rate_hz=0.0, duration_s=0.0):
    """
    Resolve automatic sample rate and duration.

    Parameters
    ----------
    spectrum : Spectrum
        Solved spectrum; its lowest and highest vibrating modes set the defaults.
    damping_ratio : float
        ζ.
    sample_rate_hz : float
        0 means SAMPLES_PER_PERIOD (20) x the highest natural frequency.
    duration_s : float
        0 means :func:`automatic_duration_s`, clamped to MAX_RESPONSE_SAMPLES
        (2e7) samples: a nearly rigid mode (planets almost on top of each
        other) would otherwise ask for hours (see :func:`sampling_note`).

    Returns
    -------
    (sample_rate_hz, sample_count) : (float, int)

    Raises
    ------
    ParameterError
        Naming ``response_duration_s`` when a duration given explicitly would
        exceed MAX_RESPONSE_SAMPLES samples, or when nothing vibrates.

    """
    vibrating = spectrum.frequencies_hz[spectrum.frequencies_hz > 0]
    if not len(vibrating):
        raise ParameterError('response_duration_s', 'needs at least one vibrating mode')
    if sample_rate_hz == 0.0:
        sample_rate_hz = SAMPLES_PER_PERIOD * vibrating[-1]
    explicit = duration_s != 0.0
    if not explicit:
        duration_s = automatic_duration_s(spectrum, damping_ratio)
    with np.errstate(over='ignore'):  # an automatic 1e300 s is clamped below
        count = duration_s * sample_rate_hz
    if count > MAX_RESPONSE_SAMPLES and not explicit:
        count = MAX_RESPONSE_SAMPLES
    elif count > MAX_RESPONSE_SAMPLES:
        raise ParameterError(
            'response_duration_s', f'gives {count:.3g} samples at {sample_rate_hz:.6g} Hz '
            f'({duration_s:.4g} s), more than {MAX_RESPONSE_SAMPLES:.0e}: shorten '
            'response_duration_s or lower response_sample_rate_hz')
    return float(sample_rate_hz), max(int(round(count)), 1)


def aliasing_warnings(spectrum, excitation, sample_rate_hz):
    """
    Warn about excited modes that ``sample_rate_hz`` cannot resolve.

    A mode at f ≥ f_s / 2 (the Nyquist frequency) is sampled exactly, but
    its samples trace a slower alias in every plot. Modes count as excited
    when their amplitude √(η(0)² + (η'(0) / ω)²) exceeds EXCITED_FRACTION of
    the largest.

    Parameters
    ----------
    spectrum : Spectrum
        Solved spectrum.
    excitation : Excitation
        Initial conditions of the response.
    sample_rate_hz : float
        The resolved sample rate f_s in Hz (see :func:`sampling`).

    Returns
    -------
    list of str
        Empty, or one warning that names the parameter, the modes (numbered
        as in :meth:`Spectrum.table`) and the rate that would resolve them.

    """
    eta0, deta0 = excitation.modal_initial_conditions(spectrum)
    f = spectrum.frequencies_hz
    omega = 2 * np.pi * f
    amplitude = np.hypot(eta0, np.divide(deta0, omega, out=np.zeros_like(deta0),
                                         where=omega > 0))
    excited = amplitude > EXCITED_FRACTION * np.max(amplitude, initial=0.0)
    aliased = np.flatnonzero(excited & (2 * f >= sample_rate_hz))
    if not len(aliased):
        return []
    modes = ', '.join(f'{i + 1} ({f[i]:.1f} Hz)' for i in aliased)
    return [f'response_sample_rate_hz: {sample_rate_hz:.6g} Hz cannot resolve excited mode(s) '
            f'{modes}: at or above the Nyquist frequency {sample_rate_hz / 2:.6g} Hz their '
            f'samples are exact but aliased; use more than {2 * f[aliased[-1]]:.6g} Hz '
            '(0 = 20 x the highest natural frequency)']


def sampling_note(spectrum, damping_ratio, sample_rate_hz=0.0, duration_s=0.0):
    """
    Return a sentence saying that the automatic duration was clamped, or ''.

    Same arguments as :func:`sampling`.
    """
    if duration_s != 0.0:
        return ''
    wanted = automatic_duration_s(spectrum, damping_ratio)
    rate, count = sampling(spectrum, damping_ratio, sample_rate_hz, duration_s)
    if wanted * rate <= MAX_RESPONSE_SAMPLES:
        return ''
    return (f'response_duration_s: the automatic length, {DECAY_TIMES:g} decay times of the '
            f'lowest vibrating mode ({wanted:.4g} s), is clamped to {count / rate:.4g} s '
            f'({MAX_RESPONSE_SAMPLES:.0e} samples at {rate:.6g} Hz); set '
            'response_duration_s to choose the length')


def excitation(text, spectrum):
    """
    Read a ``response_excitation`` setting for ``spectrum``.

    ``all_modes`` displaces every vibrating mode by η(0) = MODE_AMPLITUDE,
    ``mode K`` only mode K (1-based, as in :meth:`Spectrum.table`), and
    ``impulse DOF`` gives the DOF labelled DOF a unit initial velocity.

    Raises
    ------
    ParameterError
        Naming ``response_excitation`` and the rule.

    """
    words = text.split()
    kind = words[0] if words else ''
    if kind == 'all_modes' and len(words) == 1:
        return Excitation.all_modes(MODE_AMPLITUDE)
    n = len(spectrum.frequencies_hz)
    if kind == 'mode' and len(words) == 2:
        # Six ASCII digits at most: int() of a long (or non-ASCII) digit string raises.
        if not re.fullmatch('[0-9]{1,6}', words[1]) or not 1 <= int(words[1]) <= n:
            raise ParameterError('response_excitation',
                                 f'mode K needs a mode number K from 1 to {n}', text)
        index = int(words[1]) - 1
        if spectrum.eigenvalues[index] == 0.0:
            raise ParameterError('response_excitation',
                                 f'mode {index + 1} is a rigid-body mode (0 Hz) and does not '
                                 'vibrate', text)
        return Excitation.mode(index, MODE_AMPLITUDE)
    if kind == 'impulse' and len(words) == 2:
        if words[1] not in spectrum.dof_labels:
            raise ParameterError('response_excitation', 'impulse DOF needs one of '
                                 f'{", ".join(spectrum.dof_labels)}', text)
        return Excitation.impulse(words[1])
    raise ParameterError('response_excitation',
                         'must be all_modes, mode K or impulse DOF', text)


def response_plan(parameters, spectrum):
    """
    Return the response that ``parameters`` ask for, checked.

    Returns
    -------
    (excitation, sample_rate_hz, sample_count) : (Excitation, float, int)
        From ``response_excitation``, ``response_sample_rate_hz`` and
        ``response_duration_s`` (see :func:`sampling`).

    """
    rate, count = sampling(spectrum, parameters.modal_damping_ratio,
                           parameters.response_sample_rate_hz, parameters.response_duration_s)
    return excitation(parameters.response_excitation, spectrum), rate, count


#: The settings that switch a Rerun sink on (each simulates the response).
SINK_SETTINGS = ('rerun_recording_path', 'rerun_url', 'rerun_spawn')


def response_used(parameters):
    """Return True if a Rerun sink is on, i.e. something simulates the response."""
    return any(getattr(parameters, name) for name in SINK_SETTINGS)


def check_response(parameters, spectrum):
    """
    Check the response settings of ``parameters`` where they are used.

    ``response_excitation`` is always checked; the length (explicit
    ``response_duration_s`` x rate) only when a Rerun sink would simulate
    it (:func:`response_used`), so that no unused setting refuses a valid
    gearbox.

    Returns
    -------
    tuple or None
        The :func:`response_plan` where a sink uses it, else None.

    Raises
    ------
    ParameterError
        As :func:`response_plan` does.

    """
    if response_used(parameters):
        return response_plan(parameters, spectrum)
    excitation(parameters.response_excitation, spectrum)
    return None


def _powers(base, length):
    """
    Return base**n for n = 0 .. length - 1 (rows), one multiply per element.

    Doubling (rows [k, 2k) = rows [0, k) * base**k) is about 5x cheaper than
    a complex exp per element and accurate to ~log2(length) ulp.
    """
    powers = np.empty((length, base.size), dtype=complex)
    powers[0] = 1.0
    filled, factor = 1, base
    while filled < length:
        take = min(filled, length - filled)
        np.multiply(powers[:take], factor, out=powers[filled:filled + take])
        filled += take
        factor = factor * factor
    return powers


def iter_response(spectrum, excitation, damping_ratio, sample_rate_hz, sample_count,
                  chunk_samples=CHUNK_SAMPLES):
    """
    Yield the response in :class:`ResponseChunk` pieces, in time order.

    Parameters
    ----------
    spectrum : Spectrum
        Frequencies and mass-normalised modes.
    excitation : Excitation
        Initial conditions.
    damping_ratio : float
        Modal damping ratio ζ, 0 ≤ ζ < 1.
    sample_rate_hz : float
        Samples per simulated second.
    sample_count : int
        Total samples, the first at t = 0.
    chunk_samples : int
        Largest chunk; bounds the memory to O(chunk_samples · n).

    """
    eta0, deta0 = excitation.modal_initial_conditions(spectrum)
    omega = np.sqrt(spectrum.eigenvalues)
    vibrating = omega > 0
    omega_d = omega * np.sqrt(1.0 - damping_ratio ** 2)
    decay = damping_ratio * omega
    # η = Re(c e^{s t}) with s = -ζω + iω_d, c = η0 - i (η0' + ζ ω η0) / ω_d.
    safe_wd = np.where(vibrating, omega_d, 1.0)
    coefficient = np.where(vibrating, eta0 - 1j * (deta0 + decay * eta0) / safe_wd, 0.0)
    rate = -decay + 1j * omega_d
    step = 1.0 / sample_rate_hz
    length = min(chunk_samples, sample_count)
    phasor = _powers(np.exp(rate * step), length)
    # Decayed terms would pass through subnormal numbers, whose arithmetic
    # is ~100x slower: below NEGLIGIBLE (relative) they are zero.
    phasor[np.abs(phasor) < NEGLIGIBLE] = 0.0
    floor = NEGLIGIBLE * np.max(np.abs(coefficient), initial=0.0)
    # Re(p c) = Re p Re c - Im p Im c, without a complex temporary per chunk.
    phasor_re, phasor_im = np.ascontiguousarray(phasor.real), np.ascontiguousarray(phasor.imag)
    advance = np.exp(rate * length * step)
    start = 0
    while start < sample_count:
        size = min(length, sample_count - start)
        modal = phasor_re[:size] * coefficient.real
        modal -= phasor_im[:size] * coefficient.imag
        yield ResponseChunk((start + np.arange(size)) * step, modal, modal @ spectrum.modes.T)
        coefficient = coefficient * advance
        coefficient[np.abs(coefficient) < floor] = 0.0
        start += size


def simulate(spectrum, excitation, damping_ratio, sample_rate_hz, sample_count):
    """Return the whole response as one :class:`ResponseChunk` (short runs)."""
    chunks = list(iter_response(spectrum, excitation, damping_ratio, sample_rate_hz,
                                sample_count))
    return ResponseChunk(*(np.concatenate([getattr(c, f.name) for c in chunks])
                           for f in dataclasses.fields(ResponseChunk)))


def damping_matrix(spectrum, damping_ratio):
    """C = M Φ diag(2 ζ ω) Φᵀ M, the physical damping matching modal ζ."""
    weighted = spectrum.modes * spectrum.mass_diagonal[:, None]
    return (weighted * (2 * damping_ratio * np.sqrt(spectrum.eigenvalues))) @ weighted.T
