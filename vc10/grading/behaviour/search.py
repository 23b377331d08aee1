"""A small enumerative search over expressions of a task's own quantities (issue 36): candidate
expressions as rows of one matrix (one column per probe case), grown by the operations students
write (a clamp, an absolute value, a power, a factor, an affine map, each with its constant
fitted to the student's outputs), and the smallest that explains at least
:data:`~vc10.grading.behaviour.MIN_SHARE` of the cases.

Evaluating a few thousand candidates at once on the probe's cases is a handful of numpy
operations; a fitted constant is rounded as a student writes it (whole exponents stay whole, two
decimals at most), so a formula is said only where its rounded constants explain the cases.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from vc10.grading.behaviour import MIN_SHARE
from vc10.grading.feedback import number

MAX_UNDEFINED = 0.25  # a candidate undefined (NaN) on more of the cases than this explains nothing


@dataclass(frozen=True)
class Terms:
    """Candidate expressions, evaluated: their formulas, sizes (operations and leaves) and values
    on the cases, (k, n); ``legend`` holds the symbols each formula uses beyond the task's own."""

    texts: list[str]
    sizes: np.ndarray
    values: np.ndarray
    legend: list[frozenset[str]]

    def __len__(self) -> int:
        return len(self.texts)

    def pick(self, keep: np.ndarray) -> Terms:
        idx = np.flatnonzero(keep)
        return Terms([self.texts[i] for i in idx], self.sizes[idx], self.values[idx], [self.legend[i] for i in idx])


def join(*parts: Terms) -> Terms:
    parts = tuple(p for p in parts if len(p))
    if not parts:
        return Terms([], np.zeros(0, int), np.zeros((0, 0)), [])
    return Terms(
        [t for p in parts for t in p.texts],
        np.concatenate([p.sizes for p in parts]),
        np.concatenate([p.values for p in parts]),
        [s for p in parts for s in p.legend],
    )


@dataclass(frozen=True)
class Found:
    """The smallest expression that explains the outputs: its formula, size, the share of the cases
    it explains, its values, and the symbols it uses beyond the task's own."""

    text: str
    size: int
    share: float
    values: np.ndarray
    legend: frozenset[str]


def smallest(terms: Terms, agree: Callable[[np.ndarray], np.ndarray]) -> Found | None:
    """The candidate of the least size whose values ``agree`` (rows -> (k, n) bool) on at least
    :data:`MIN_SHARE` of the cases; of equal sizes, the one that explains most (then the first)."""
    if not len(terms):
        return None
    undefined = ~np.isfinite(terms.values)  # normalize() of a zero vector: GLSL leaves it undefined
    with np.errstate(invalid="ignore", over="ignore"):
        shares = (agree(terms.values) | undefined).mean(axis=1)
    shares[undefined.mean(axis=1) > MAX_UNDEFINED] = 0.0
    fits = np.flatnonzero(shares >= MIN_SHARE)
    if not len(fits):
        return None
    order = np.lexsort((np.arange(len(fits)), -shares[fits], terms.sizes[fits]))
    i = int(fits[order[0]])
    return Found(terms.texts[i], int(terms.sizes[i]), float(shares[i]), terms.values[i], terms.legend[i])


def exponent_text(e: float) -> str:
    return f"{e:g}"


def rounded_exponent(e: np.ndarray) -> np.ndarray:
    """Fitted exponents as a student writes them: whole numbers stay whole, else one decimal."""
    whole = np.round(e)
    return np.where(np.abs(e - whole) < 0.05 * np.maximum(1.0, np.abs(e)), whole, np.round(e, 1))


def fit_power(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """(k,) exponents e with y ~ f x^e (a factor f allowed: fitted beside e), by least squares of
    log y on log x where both lie in (0, 1) and x is not ~1 (there every exponent agrees); NaN where
    too few cases tell. Only those entries are taken logs of (most cases of a highlight are 0)."""
    y = np.broadcast_to(y, x.shape)
    with np.errstate(invalid="ignore"):
        use = (x > 0.3) & (x < 0.995) & (y > 1e-3) & (y < 0.999)
    rows, cols = np.nonzero(use)
    k = len(x)
    lx, ly = np.log(x[rows, cols].astype(np.float64)), np.log(y[rows, cols].astype(np.float64))
    cnt = np.bincount(rows, minlength=k)
    sx, sy = np.bincount(rows, lx, k), np.bincount(rows, ly, k)
    sxx, sxy = np.bincount(rows, lx * lx, k), np.bincount(rows, lx * ly, k)
    with np.errstate(divide="ignore", invalid="ignore"):
        e = (sxy - sx * sy / cnt) / (sxx - sx * sx / cnt)
    return np.where(cnt >= 5, rounded_exponent(e), np.nan)


def fit_scale(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """(k,) factors f with y ~ f x (least squares where x is not ~0), rounded to two decimals."""
    use = (np.abs(x) > 0.05) & np.isfinite(y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xs, ys = np.where(use, x, 0.0), np.where(use, y, 0.0)
        f = (xs * ys).sum(axis=1) / (xs * xs).sum(axis=1)
    return np.where(use.sum(axis=1) >= 5, np.round(f, 2), np.nan)


def fit_affine(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(k,) a, b with y ~ a x + b (least squares on the finite cases), rounded to two decimals."""
    use = np.isfinite(x) & np.isfinite(y)
    cnt = np.maximum(use.sum(axis=1), 1)
    xs, ys = np.where(use, x, 0.0), np.where(use, y, 0.0)
    mx, my = xs.sum(axis=1) / cnt, ys.sum(axis=1) / cnt
    with np.errstate(divide="ignore", invalid="ignore"):
        a = (np.where(use, (x - mx[:, None]) * (y - my[:, None]), 0.0)).sum(axis=1) / (
            np.where(use, (x - mx[:, None]) ** 2, 0.0)
        ).sum(axis=1)
    b = my - a * mx
    return np.round(a, 2), np.round(b, 2)


def grown(base: Terms, target: np.ndarray, bounded: np.ndarray) -> Terms:
    """``base`` with each term raised to a fitted power (where it is ``bounded`` to [0, 1]), and each
    term and power times a fitted factor and in a fitted affine map."""
    x, y = base.values, target[None, :]
    e = fit_power(np.where(bounded[:, None], x, np.nan), y)
    e = np.where(bounded & np.isfinite(e) & (e != 1) & (e != 0), e, np.nan)
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        powered = np.power(np.where(bounded[:, None], x, np.nan), e[:, None])
    ok_e = np.isfinite(e)
    powers = Terms(
        [f"{_grouped(t)}^{exponent_text(float(k))}" for t, k, o in zip(base.texts, e, ok_e) if o],
        base.sizes[ok_e] + 1,
        powered[ok_e],
        [s for s, o in zip(base.legend, ok_e) if o],
    )
    both = join(base, powers)
    f = fit_scale(both.values, target[None, :])
    ok_f = np.isfinite(f) & (f != 1) & (f != 0)
    scaled = Terms(
        [f"{number(k)} * {bracketed(t)}" for t, k, o in zip(both.texts, f, ok_f) if o],
        both.sizes[ok_f] + 1,
        both.values[ok_f] * f[ok_f, None],
        [s for s, o in zip(both.legend, ok_f) if o],
    )
    a, b = fit_affine(both.values, target[None, :])
    ok_a = np.isfinite(a) & np.isfinite(b) & (a != 0) & (b != 0)
    affine = Terms(
        [_affine(t, ka, kb) for t, ka, kb, o in zip(both.texts, a, b, ok_a) if o],
        both.sizes[ok_a] + 2,
        both.values[ok_a] * a[ok_a, None] + b[ok_a, None],
        [s for s, o in zip(both.legend, ok_a) if o],
    )
    return join(powers, scaled, affine)


SCREEN = 4  # products are screened on every SCREEN-th case first, then the survivors checked on all
SCREEN_SHARE = 0.9  # the share of the screened cases a product must explain to be checked on all


def products(
    factors: Terms,
    base: Terms,
    target: np.ndarray,
    agree: Callable[[np.ndarray, slice], np.ndarray],
    max_size: int,
    op: str = "*",
) -> Found | None:
    """The smallest product (``op`` "*") or sum ("+") of a factor and a term of ``base`` (a power of
    the term fitted to what the factor leaves of the outputs) that explains the outputs
    (``agree(values, columns)``): all pairs on a sample of the cases, then those that pass on every case."""
    cols = slice(None, None, SCREEN)
    bx, y = base.values[:, cols], target[cols]
    keep: list[tuple[int, int, float]] = []  # (factor, term, exponent or 1)
    for i, f in enumerate(factors.values):
        fx = f[cols]
        with np.errstate(divide="ignore", invalid="ignore"):
            rest = np.where(fx > 0.05, y / fx, np.nan) if op == "*" else y - fx
        e = fit_power(bx, rest[None, :])
        e = np.where(np.isfinite(e) & (e != 0), e, 1.0)
        for power in (np.ones_like(e), e):
            with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
                vals = _combined(np.power(bx, power[:, None]), fx[None, :], op)
                share = (agree(vals, cols) | ~np.isfinite(vals)).mean(axis=1)
            keep += [(i, int(j), float(power[j])) for j in np.flatnonzero(share >= SCREEN_SHARE)]
    keep = [k for k in dict.fromkeys(keep) if factors.sizes[k[0]] + base.sizes[k[1]] + 1 + (k[2] != 1) <= max_size]
    if not keep:
        return None
    texts, sizes, rows, legend = [], [], [], []
    for i, j, k in keep:
        hat = "" if k == 1 else f"^{exponent_text(k)}"
        texts.append(f"{factors.texts[i]} {op} {_grouped(base.texts[j]) if hat else base.texts[j]}{hat}")
        sizes.append(factors.sizes[i] + base.sizes[j] + 1 + (k != 1))
        with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
            rows.append(_combined(np.power(base.values[j], k), factors.values[i], op))
        legend.append(base.legend[j] | factors.legend[i])
    return smallest(Terms(texts, np.array(sizes), np.array(rows), legend), lambda v: agree(v, slice(None)))


def _combined(term: np.ndarray, factor: np.ndarray, op: str) -> np.ndarray:
    return term * factor if op == "*" else term + factor


def _grouped(text: str) -> str:
    """A term ready for ``^``: a bare dot product in brackets, a call or |x| as it is."""
    plain = text.startswith(("clamp(", "max(", "|")) and text.endswith((")", "|")) and " - " not in text
    return text if plain else f"({text})"


def bracketed(text: str) -> str:
    """A term ready to be multiplied: in brackets where it is a sum."""
    return f"({text})" if " + " in text or " - " in text else text


def _affine(text: str, a: float, b: float) -> str:
    """``a x + b`` as written: ``0.5 * N.L + 0.5``, ``1 - x``."""
    mag = text if abs(a) == 1 else f"{number(abs(a))} * {bracketed(text)}"
    if a < 0 < b:
        return f"{number(b)} - {mag}"
    return f"{'-' if a < 0 else ''}{mag} {'+' if b > 0 else '-'} {number(abs(b))}"
