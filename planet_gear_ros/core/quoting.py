# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Text from outside in log lines, refusals and ``/diagnostics``: escaped, clipped, bounded.

A peer chooses parameter values, topic contents and file contents; what the
node says about them must not grow with them (a 100 kB joint name, a 1e6-value
list) nor forge a line (a newline in a path). Every quoted input goes
through :func:`quote`, every other text from outside through :func:`clip`;
both cost time in proportion to their limit, not to the input.
"""

import re
import reprlib

#: Longest quoted input in a refusal (characters, escapes included).
QUOTE_LIMIT = 80
#: Longest text of a refusal's rule or name (characters).
TEXT_LIMIT = 400
# C0 and C1 controls, DEL, and the Unicode line and paragraph separators.
_CONTROL = re.compile('[\x00-\x1f\x7f-\x9f\u2028\u2029]')


def escape(text):
    r"""Return ``text`` with every control character written as ``\xNN`` / ``\uNNNN``."""
    return _CONTROL.sub(lambda m: m.group().encode('unicode_escape').decode('ascii'), text)


def clip(text, limit=TEXT_LIMIT):
    """
    Return ``text`` escaped and cut to at most about ``limit`` characters.

    A cut text ends in ``… (N characters)`` so that a reader knows its size.
    """
    text = str(text)
    size = len(text)
    if size > limit:
        return f'{escape(text[:limit])[:limit]}… ({size} characters)'
    shown = escape(text)
    return shown if len(shown) <= limit else f'{shown[:limit]}… ({size} characters)'


class _BoundedRepr(reprlib.Repr):
    """A repr whose cost is bounded: few levels and items, no huge-integer repr."""

    def __init__(self, limit):
        super().__init__()
        self.maxlevel, self.maxstring, self.maxlong, self.maxother = 2, limit, 40, limit
        self.maxtuple = self.maxlist = self.maxarray = 6
        self.maxdict = self.maxset = self.maxfrozenset = self.maxdeque = 4

    def repr_int(self, x, level):
        # repr() of an int of more than 4300 digits raises (Python's digit limit).
        if x.bit_length() > 128:
            return f'<integer of about {int(x.bit_length() * 0.30103) + 1} digits>'
        return super().repr_int(x, level)

    def repr_str(self, x, level):
        return repr(x) if len(x) <= self.maxstring else (
            f'{x[:self.maxstring]!r}… ({len(x)} characters)')


def quote(value, limit=QUOTE_LIMIT):
    """Return a short, escaped repr of ``value``: at most about ``limit`` characters."""
    shown = _BoundedRepr(limit).repr(value)
    return clip(shown, limit + 24)


def reason_kind(rule):
    """
    Return the kind of a refusal's ``rule``: its words before the first quote, bracket or number.

    Throttles count refusals by kind, so that a peer cannot bypass them by
    varying the quoted part (a new long joint name in every message).
    """
    return re.split(r'[\'"(\[{0-9]', str(rule)[:TEXT_LIMIT], maxsplit=1)[0].strip()
