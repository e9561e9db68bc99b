# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The gearbox in operation: its parameters, kinematics and mesh phasing.

Plain numbers and arrays, so that the same functions serve a model whose
natural frequencies do not depend on speed (the paper's fixed carrier) and
one whose frequencies do (a rotating carrier with gyroscopic terms). Speeds
are those of the driven member in rad/s, frequencies in Hz. Critical
speeds and live margins are in :mod:`.resonance`, the /diagnostics content
in :mod:`.diagnostics`, the per-revision analysis in :mod:`.campbell`.

* Kinematics (Willis): z_s ω_s + z_r ω_r = (z_s + z_r) ω_c, the held
  member at rest; the mesh frequency f_m = z_s |ω_s - ω_c| / 2π
  = z_r |ω_r - ω_c| / 2π is proportional to the input speed.
* Phasing (Parker, J. Sound Vib. 236 (2000) 561-573, refined by wave
  number): with N equally spaced planets, harmonic l of f_m excites a mode
  of cyclic wave number k only if l z_s ≡ ±k (mod N); k = 0 are the
  rotational modes, k = 1 the translational ones, k ≥ 2 the planet modes.
  Unequal spacing suppresses nothing.
"""

import dataclasses
import math

import numpy as np

from planet_gear_ros.core.formulations import CLASSES
from planet_gear_ros.core.schema import ParameterError, ParameterSpec
from planet_gear_ros.core.units import TWO_PI

MEMBERS = ('sun', 'carrier', 'ring')
#: Mode classes of the spectrum, plus 'mixed'; the index is the class code.
MODE_CLASSES = CLASSES + ('mixed',)

OPERATION_SCHEMA = (
    ParameterSpec('sun_teeth', 'int', 20, '', 'z_s', 1, 10000, 'operation',
                  'number of teeth of the sun (defaults per model fit its pitch radii at one '
                  "module: the paper's 0.06 m is 20 teeth at 6 mm)"),
    ParameterSpec('planet_teeth', 'int', 40, '', 'z_p', 1, 10000, 'operation',
                  "number of teeth of each planet (the paper's: 40 at 6 mm, 0.12 m)"),
    ParameterSpec('ring_teeth', 'int', 100, '', 'z_r', 1, 10000, 'operation',
                  "number of teeth of the ring (the paper's: 100 at 6 mm, 0.30 m)"),
    # The default fits a rotating carrier; a formulation with a fixed
    # carrier overrides it (Formulation.common_defaults).
    ParameterSpec('held_member', 'str', 'ring', '', '', None, None, 'operation',
                  'member held at rest: sun, carrier or ring (default per model: the '
                  "paper's fixed carrier; the ring where the carrier turns)"),
    ParameterSpec('driven_member', 'str', 'sun', '', '', None, None, 'operation',
                  'member whose speed input_speed / joint_states report: sun, carrier or ring'),
    ParameterSpec('max_input_speed', 'float', 200.0 * math.pi, 'rad/s', 'Omega_max', 1.0e-6,
                  1.0e5, 'operation',
                  'highest speed of the driven member (default 6000 rpm); critical speeds are '
                  'sought in [0, this], faster speed messages are rejected'),
    ParameterSpec('min_operating_speed', 'float', 0.0, 'rad/s', 'Omega_op', 0.0, 1.0e5,
                  'operation',
                  'lowest speed of the driven member in steady operation (0: from standstill); '
                  '[this, max_input_speed] is the operating range, shaded in the Campbell '
                  'diagram: the critical speeds below it are passed in run-up only'),
    ParameterSpec('mesh_harmonics', 'int', 3, '', 'K', 1, 50, 'operation',
                  'harmonics 1..K of the mesh frequency that are checked'),
    ParameterSpec('campbell_speed_count', 'int', 50, '', 'S', 2, 10000, 'operation',
                  'speeds sampled on [0, max_input_speed] for the Campbell diagram and for '
                  'critical speeds of speed-dependent models'),
    ParameterSpec('speed_timeout', 'float', 1.0, 's', '', 1.0e-3, 3600.0, 'operation',
                  'the resonance status turns STALE when no speed arrived for this long'),
    ParameterSpec('speed_joint_name', 'str', '', '', '', None, None, 'operation',
                  "joint of joint_states whose velocity is the driven member's speed; "
                  'empty = joint_states is ignored'),
    ParameterSpec('margin_warn_percent', 'float', 10.0, '%', '', 0.0, 1000.0, 'operation',
                  'separation margin below which the status is WARN (API 617 / 613: 10 %)'),
    ParameterSpec('margin_error_percent', 'float', 5.0, '%', '', 0.0, 1000.0, 'operation',
                  'separation margin below which the status is ERROR'),
    ParameterSpec('margin_hysteresis_percent', 'float', 1.0, '%', '', 0.0, 100.0, 'operation',
                  'deadband of the status: a WARN or ERROR clears only once the margin '
                  'exceeds its threshold by this many points'),
    ParameterSpec('diagnostic_hardware_id', 'str', '', '', '', None, None,
                  'operation', 'hardware_id of the resonance status on /diagnostics; empty = '
                  "the node's fully qualified name (e.g. /rig1/modal_node), distinct per rig"),
)


@dataclasses.dataclass(frozen=True)
class MemberSpeeds:
    """Absolute angular velocities in rad/s (planet: its spin, inertial frame)."""

    sun: object
    carrier: object
    ring: object
    planet: object


@dataclasses.dataclass(frozen=True)
class Gearing:
    """
    Tooth counts and which member is held and which is driven.

    Raises
    ------
    ParameterError
        For a tooth count below 1, an unknown member, or held == driven.

    """

    sun_teeth: int
    planet_teeth: int
    ring_teeth: int
    held: str = 'carrier'
    driven: str = 'sun'

    def __post_init__(self):
        for name in ('sun_teeth', 'planet_teeth', 'ring_teeth'):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
                raise ParameterError(name, 'must be a whole number of teeth >= 1', value)
        for name, value in (('held_member', self.held), ('driven_member', self.driven)):
            if value not in MEMBERS:
                raise ParameterError(name, f'must be one of {", ".join(MEMBERS)}', value)
        if self.held == self.driven:
            raise ParameterError('driven_member', f'must differ from held_member '
                                 f'({self.held!r}): a held member cannot be driven', self.driven)

    @classmethod
    def from_values(cls, values):
        """Build from a parameter set with the attributes of :data:`OPERATION_SCHEMA`."""
        return cls(values.sun_teeth, values.planet_teeth, values.ring_teeth,
                   values.held_member, values.driven_member)

    @property
    def ratios(self):
        """Member speeds per unit input speed (dimensionless), from Willis."""
        # z_s ω_s + z_r ω_r - (z_s + z_r) ω_c = 0 with ω_held = 0, ω_driven = 1.
        coefficient = {'sun': self.sun_teeth, 'ring': self.ring_teeth,
                       'carrier': -(self.sun_teeth + self.ring_teeth)}
        output = next(m for m in MEMBERS if m not in (self.held, self.driven))
        ratio = {self.held: 0.0, self.driven: 1.0,
                 output: -coefficient[self.driven] / coefficient[output]}
        # Sun-planet contact: z_s (ω_s - ω_c) = -z_p (ω_p - ω_c).
        planet = ratio['carrier'] - self.sun_teeth / self.planet_teeth * (
            ratio['sun'] - ratio['carrier'])
        return MemberSpeeds(ratio['sun'], ratio['carrier'], ratio['ring'], planet)

    def member_speeds(self, input_speed):
        """Return :class:`MemberSpeeds` in rad/s for the driven member at ``input_speed``."""
        r = self.ratios
        return MemberSpeeds(r.sun * input_speed, r.carrier * input_speed,
                            r.ring * input_speed, r.planet * input_speed)

    @property
    def mesh_hz_per_rad_s(self):
        """Mesh frequency per unit input speed, c = z_s |ω_s - ω_c| / (2π Ω), in Hz/(rad/s)."""
        r = self.ratios
        return self.sun_teeth * abs(r.sun - r.carrier) / TWO_PI

    def mesh_frequency_hz(self, input_speed):
        """Return f_m = c |Ω| in Hz for the input speed Ω in rad/s."""
        return self.mesh_hz_per_rad_s * np.abs(input_speed)


def validate(values):
    """
    Refuse operation parameters that cannot describe a running gearbox.

    Raises
    ------
    ParameterError
        From :class:`Gearing`, when margin_error_percent exceeds
        margin_warn_percent, or min_operating_speed exceeds max_input_speed.

    """
    Gearing.from_values(values)
    if values.margin_error_percent > values.margin_warn_percent:
        raise ParameterError('margin_error_percent', 'must not exceed margin_warn_percent '
                             f'({values.margin_warn_percent:g} %)', values.margin_error_percent)
    if values.min_operating_speed > values.max_input_speed:
        raise ParameterError('min_operating_speed', 'must not exceed max_input_speed '
                             f'({values.max_input_speed:g} rad/s)', values.min_operating_speed)


def warnings(values, planet_count, equally_spaced=True, pitch_radii=None,
             fixed_carrier_model=False):
    """
    Geometry that breaks the usual rules but is not refused.

    Parameters
    ----------
    values
        Parameters with the attributes of :data:`OPERATION_SCHEMA`.
    planet_count : int
        Number of planets N.
    equally_spaced : bool
        The planets are meant to be equally spaced (assembly condition checked).
    pitch_radii : tuple of float, optional
        (sun, planet, ring) pitch radii in m of the formulation, to compare
        the modules 2 r / z.
    fixed_carrier_model : bool
        The formulation has no carrier rotation (no gyroscopic terms).

    Returns
    -------
    list of str

    """
    gearing = Gearing.from_values(values)
    zs, zp, zr = gearing.sun_teeth, gearing.planet_teeth, gearing.ring_teeth
    found = []
    if zr != zs + 2 * zp:
        found.append(f'ring_teeth = {zr} differs from sun_teeth + 2 planet_teeth = {zs + 2 * zp} '
                     '(the rule for unshifted gears on one centre distance)')
    if equally_spaced and (zs + zr) % planet_count:
        found.append(f'(sun_teeth + ring_teeth) / planet_count = {zs + zr}/{planet_count} is not '
                     'an integer: equally spaced planets cannot be assembled, so the phasing '
                     'rules may not hold')
    if pitch_radii is not None:
        modules = [2.0 * r / z for r, z in zip(pitch_radii, (zs, zp, zr))]
        if max(modules) > 1.01 * min(modules):
            found.append('the pitch radii and tooth counts give different modules 2r/z (sun, '
                         'planet, ring: ' + ', '.join(f'{1e3 * m:.4g}' for m in modules) + ' mm)')
    if fixed_carrier_model and gearing.ratios.carrier != 0.0:
        found.append(f'held_member = {gearing.held!r} turns the carrier, but this model has a '
                     'fixed carrier: its gyroscopic and centripetal effects are not included')
    return found


def parameter_warnings(parameters):
    """
    Return :func:`warnings` for a parameter set, with its formulation's geometry.

    The planet count and spacing, the pitch radii
    (:meth:`~planet_gear_ros.core.formulations.Formulation.pitch_radii`) and
    whether the model's carrier can turn come from the formulation.
    """
    form = parameters.formulation
    return warnings(parameters, parameters.planet_count,
                    is_equally_spaced(form.angles_rad(parameters)),
                    form.pitch_radii(parameters), not form.speed_dependent(parameters))


@dataclasses.dataclass(frozen=True)
class Phasing:
    """
    Which cyclic wave numbers each mesh harmonic excites (Parker 2000).

    With equally spaced planets ψ_n = 2π n / N the harmonic l of mesh n
    carries the phase l z ψ_n (z = z_s at the sun mesh, z_r at the ring
    mesh); its projection on a mode of wave number k is proportional to
    Σ_n exp(i (l z ∓ k) ψ_n), which vanishes unless l z ≡ ±k (mod N).
    Both meshes are checked, so a gearbox that breaks the assembly
    condition still gets the union of what they excite.
    """

    sun_teeth: int
    ring_teeth: int
    planet_count: int
    equally_spaced: bool = True

    def residues(self, harmonic):
        """Return the wave numbers (0..N//2) that ``harmonic`` excites."""
        n = self.planet_count
        found = set()
        for teeth in (self.sun_teeth, self.ring_teeth):
            r = (harmonic * teeth) % n
            found.add(min(r, n - r))
        return frozenset(found)

    def excited(self, harmonic, wave_numbers):
        """
        Return True where ``harmonic`` excites a mode of wave number k.

        ``wave_numbers`` is an int or array; k < 0 (unknown, e.g. a mixed
        mode) counts as excited, and so does everything for unequal spacing.
        """
        k = np.asarray(wave_numbers)
        if not self.equally_spaced:
            return np.ones(k.shape, dtype=bool)
        n = self.planet_count
        folded = np.minimum(k % n, (-k) % n)
        hit = k < 0
        for residue in self.residues(harmonic):   # np.isin costs ~0.2 ms here
            hit = hit | (folded == residue)
        return hit

    def excited_classes(self, harmonic):
        """Return the mode classes that ``harmonic`` can excite, in MODE_CLASSES order."""
        # Planet modes (2 <= k <= N/2) exist for N >= 4 only.
        present = {'rotational': [0], 'translational': [1],
                   'planet': list(range(2, self.planet_count // 2 + 1))}
        return tuple(c for c, ks in present.items()
                     if ks and bool(np.any(self.excited(harmonic, ks))))


def is_equally_spaced(angles_rad, tolerance=1e-9):
    """Return True when the planet angles (rad) are N equal steps of 2π/N, in any order."""
    wrapped = np.sort(np.mod(np.asarray(angles_rad, dtype=float), TWO_PI))
    if len(wrapped) < 2:
        return True
    gaps = np.diff(np.append(wrapped, wrapped[0] + TWO_PI))
    return bool(np.all(np.abs(gaps - TWO_PI / len(wrapped)) <= tolerance))
