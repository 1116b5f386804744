"""Second-order forward derivatives: a value with its gradient and Hessian, carried through
arithmetic, so that a contact gap written as a formula of the positions has its exact derivatives.

Owns :class:`Jet`, the vector operations on jets (:func:`stack`, :func:`dot`, :func:`cross`,
:func:`unit`) and the C2 step that fades a term in (:func:`fade`). Used where a gap depends on many
positions through normalisations and closest points, whose derivatives by hand would be long and
easy to get wrong: the curved patches of ``model.smooth_surface`` and the edge-edge gaps of
``model.self_contact``. Tested against finite differences where they are used.
"""

from __future__ import annotations

import numpy as np


class Jet:
    """P values of m components with their first and second derivatives in n variables:
    v (P, m), d (P, m, n), h (P, m, n, n) (None: zero, a linear quantity)."""

    __slots__ = ("v", "d", "h")

    def __init__(self, v, d, h=None):
        self.v, self.d, self.h = v, d, h

    @staticmethod
    def constant(v, n: int) -> Jet:
        v = np.asarray(v, float)
        return Jet(v, np.zeros(v.shape + (n,)))

    def __add__(self, o):
        if not isinstance(o, Jet):
            return Jet(self.v + o, self.d, self.h)
        return Jet(self.v + o.v, self.d + o.d, _add(self.h, o.h))

    __radd__ = __add__

    def __neg__(self):
        return Jet(-self.v, -self.d, None if self.h is None else -self.h)

    def __sub__(self, o):
        return self + (-o)

    def __rsub__(self, o):
        return (-self) + o

    def __mul__(self, o):
        if not isinstance(o, Jet):  # a number, or one per value (P, m)
            o = np.asarray(o, float)
            return Jet(self.v * o, self.d * o[..., None], None if self.h is None else self.h * o[..., None, None])
        v = self.v * o.v
        d = self.d * o.v[..., None] + self.v[..., None] * o.d
        outer = self.d[..., :, None] * o.d[..., None, :]
        h = outer + np.swapaxes(outer, -1, -2)
        if self.h is not None:
            h = h + self.h * o.v[..., None, None]
        if o.h is not None:
            h = h + self.v[..., None, None] * o.h
        return Jet(v, d, h)

    __rmul__ = __mul__

    def comp(self, i: int) -> Jet:
        s = slice(i, i + 1)
        return Jet(self.v[:, s], self.d[:, s], None if self.h is None else self.h[:, s])

    def total(self) -> Jet:
        """The sum of the components (m = 1)."""
        return Jet(self.v.sum(1, keepdims=True), self.d.sum(1, keepdims=True),
                    None if self.h is None else self.h.sum(1, keepdims=True))

    def apply(self, f, f1, f2) -> Jet:
        """f of each component, with its derivatives f1 and f2 at the values."""
        a, b, c = f(self.v), f1(self.v), f2(self.v)
        h = c[..., None, None] * self.d[..., :, None] * self.d[..., None, :]
        if self.h is not None:
            h = h + b[..., None, None] * self.h
        return Jet(a, b[..., None] * self.d, h)


def _add(a, b):
    return b if a is None else a if b is None else a + b


def stack(jets: list[Jet]) -> Jet:
    h = [j.h for j in jets]
    if all(x is None for x in h):
        hh = None
    else:
        z = next(x for x in h if x is not None)
        hh = np.concatenate([np.zeros_like(z[:, :1]) if x is None else x for x in h], axis=1)
    return Jet(np.concatenate([j.v for j in jets], 1), np.concatenate([j.d for j in jets], 1), hh)


def dot(a: Jet, b: Jet) -> Jet:
    return (a * b).total()


def cross(a: Jet, b: Jet) -> Jet:
    a0, a1, a2 = (a.comp(i) for i in range(3))
    b0, b1, b2 = (b.comp(i) for i in range(3))
    return stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def unit(a: Jet) -> Jet:
    inv = dot(a, a).apply(lambda s: s ** -0.5, lambda s: -0.5 * s ** -1.5, lambda s: 0.75 * s ** -2.5)
    return a * inv


def quintic_step(u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The C2 quintic step, 0 below 0 and 1 above 1, with its first and second derivatives."""
    u = np.clip(u, 0.0, 1.0)
    return u ** 3 * (10 - 15 * u + 6 * u ** 2), 30 * u ** 2 * (1 - u) ** 2, 60 * u * (1 - u) * (1 - 2 * u)


def fade(j: Jet, start: float, width: float) -> Jet:
    """The quintic step of (j - start) / width, as a jet: 0 below start, 1 from start + width, C2."""
    f, f1, f2 = quintic_step((j.v - start) / width)
    return j.apply(lambda v: f, lambda v: f1 / width, lambda v: f2 / width ** 2)
