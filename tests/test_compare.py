"""Metrics against hand-computed values on small arrays."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vc10.compare.general import window_failing
from vc10.compare.metrics import compare, pixel_stats
from vc10.compare.tolerance import Tolerance


def frame(h=4, w=5, value=(100, 100, 100, 255)):
    return np.full((h, w, 4), value, np.uint8)


def test_identical_frames_match():
    c = compare(frame(), frame())
    assert c.passed and c.rms == 0 and c.max_abs == (0, 0, 0) and c.window_failing == 0


def test_hand_computed_rms_max_and_shift():
    a, b = frame(), frame()
    b[0, 0, 0] = 110  # one channel of one pixel off by 10
    c = compare(a, b, Tolerance(threshold=8, window=0, max_failing=1, max_rms=99, max_mean_shift=99))
    # RMS over 4*5 pixels * 3 channels = 60 values: sqrt(100 / 60)
    assert math.isclose(c.rms, math.sqrt(100 / 60))
    assert c.max_abs == (10, 0, 0)
    assert math.isclose(c.mean_shift[0], 10 / 20) and c.mean_shift[1] == 0
    assert math.isclose(c.over_threshold, 1 / 20)
    assert math.isclose(c.window_failing, 1 / 20)


def test_size_mismatch_is_reported_not_raised():
    c = compare(frame(4, 5), frame(5, 4))
    assert not c.size_ok and not c.passed
    assert c.reasons == ("size mismatch: expected 5x4, obtained 4x5",)


def test_nan_and_inf_are_mismatches():
    a = np.zeros((3, 3, 4), np.float32)
    b = a.copy()
    b[1, 1, 0] = np.nan
    b[0, 0, 2] = np.inf
    # The trap: the naive test lets NaN through.
    assert not (np.abs(a - b) > 8 / 255).any(axis=-1)[1, 1]
    c = compare(a, b, Tolerance(max_failing=1, max_rms=1e9, max_mean_shift=1e9))
    assert c.nonfinite == 2 and not c.passed
    assert c.max_abs[0] == math.inf
    assert window_failing(a, b, 8)[1, 1] and window_failing(a, b, 8)[0, 0]


def test_alpha_is_reported_separately():
    a, b = frame(), frame()
    b[..., 3] = 0
    c = compare(a, b)
    assert c.max_abs_alpha == 255 and c.rms == 0 and c.passed


def test_float_and_uint8_share_the_255_scale():
    a = frame(value=(51, 102, 153, 255))
    f = a.astype(np.float32) / 255
    c = compare(a, f)
    assert c.max_abs[0] < 1e-4


def test_window_forgives_a_one_pixel_edge_shift():
    a = np.zeros((20, 20, 4), np.uint8)
    a[..., 3] = 255
    b = a.copy()
    a[:, 10:, :3] = 200  # edge at x = 10
    b[:, 11:, :3] = 200  # edge at x = 11
    exact = compare(a, b, Tolerance(window=0, max_failing=0))
    assert not exact.passed and math.isclose(exact.over_threshold, 1 / 20)
    fuzzy = compare(a, b, Tolerance(window=1, max_failing=0, max_rms=99))
    assert fuzzy.window_failing == 0


def test_window_does_not_forgive_a_wrong_highlight():
    a = np.full((20, 20, 4), 60, np.uint8)
    a[..., 3] = 255
    b = a.copy()
    b[8:11, 8:11, :3] = 250  # a 3x3 highlight that is not in the expected frame
    c = compare(a, b, Tolerance(window=1, max_failing=0, max_rms=99, max_mean_shift=99))
    assert not c.passed and c.window_failing > 0
    # Both directions: a missing highlight fails as well.
    c2 = compare(b, a, Tolerance(window=1, max_failing=0, max_rms=99, max_mean_shift=99))
    assert not c2.passed


def test_mean_shift_catches_a_uniform_small_brightening():
    a = frame(40, 40)
    b = a.copy()
    b[..., :3] += 2  # below any per-pixel threshold
    c = compare(a, b)
    assert c.window_failing == 0 and not c.passed and "mean shift" in c.reasons[0]


def test_mask_limits_the_comparison():
    a, b = frame(), frame()
    b[0, :, :3] = 0
    mask = np.ones((4, 5), bool)
    mask[0] = False
    assert not compare(a, b).passed
    c = compare(a, b, mask=mask)
    assert c.passed and c.pixels == 15
    with pytest.raises(ValueError, match="mask is"):
        compare(a, b, mask=np.ones((2, 2), bool))


def test_flip_metrics():
    pytest.importorskip("flip_evaluator")
    rng = np.random.default_rng(0)
    a = rng.integers(0, 256, (32, 32, 4), dtype=np.uint8)
    same = compare(a, a, flip=True)
    assert same.flip_mean == 0
    b = a.copy()
    b[:16, :, :3] = 255 - b[:16, :, :3]
    diff = compare(a, b, flip=True)
    assert diff.flip_mean > 0.1 and diff.flip_percentiles["p99"] >= diff.flip_percentiles["p50"]


def test_pixel_stats():
    a, b = frame(), frame()
    b[0, 0, :3] = 109
    s = pixel_stats(a, b)
    assert math.isclose(s.within8, 19 / 20) and math.isclose(s.rms, math.sqrt(81 * 3 / 60))


def test_box_mean_against_brute_force():
    from vc10.compare.general import box_mean

    rng = np.random.default_rng(3)
    for h, w, size in ((40, 50, 5), (40, 50, 33), (10, 12, 33), (7, 9, 1)):
        v = rng.integers(-255, 256, (h, w, 3)).astype(np.int16)
        r = size // 2
        brute = np.array(
            [
                [v[max(0, i - r) : i + r + 1, max(0, j - r) : j + r + 1].reshape(-1, 3).mean(0) for j in range(w)]
                for i in range(h)
            ]
        )
        np.testing.assert_allclose(box_mean(v, None, size), brute, atol=1e-12)
        wts = (rng.random((h, w)) > 0.3).astype(float)
        got = box_mean(v.astype(float), wts, size)
        for i, j in ((0, 0), (h // 2, w // 2), (h - 1, w - 1)):
            sl = (slice(max(0, i - r), i + r + 1), slice(max(0, j - r), j + r + 1))
            ww = wts[sl]
            if ww.sum():
                np.testing.assert_allclose(got[i, j], (v[sl] * ww[..., None]).reshape(-1, 3).sum(0) / ww.sum())


def test_local_shift_is_the_largest_regional_mean():
    from vc10.compare.general import local_shift

    a = np.full((200, 200, 4), 100, np.uint8)
    b = a.copy()
    b[80:113, 90:123, 1] += 3  # a 33x33 square brightened by 3 in green
    assert math.isclose(local_shift(a, b, 33), 3.0)
    assert math.isclose(local_shift(a, b, 65), 3 * 33 * 33 / 65**2)  # diluted in a larger window


def test_the_window_test_looks_both_ways():
    # A one-pixel white line on black: from black to the line's frame every black pixel finds a
    # black neighbour (a one-way test passes it); from the line to black no white is found.
    from vc10.compare.general import window_failing

    black = np.zeros((20, 20, 4), np.uint8)
    black[..., 3] = 255
    line = black.copy()
    line[:, 10, :3] = 255
    for expected, obtained in ((black, line), (line, black)):
        failing = window_failing(expected, obtained, 24)
        assert failing[:, 10].all() and failing.sum() == 20
        assert not compare(expected, obtained).passed


def test_the_default_per_pixel_threshold_is_24():
    # Isolated pixels off by 30/255 on 0.2 % of the frame fail only through the window test (RMS,
    # mean and local shifts stay within their limits); 20/255 passes: the threshold lies between.
    rng = np.random.default_rng(1)
    base = np.full((360, 480, 4), 128, np.uint8)
    where = rng.choice(base.shape[0] * base.shape[1], size=int(0.002 * 360 * 480), replace=False)
    for delta, passes in ((20, True), (30, False)):
        other = base.copy().reshape(-1, 4)
        other[where, :3] += delta
        c = compare(base, other.reshape(base.shape))
        assert c.passed is passes, c.summary()
        assert c.rms < Tolerance().max_rms and c.local_shift < Tolerance().max_local_shift


@pytest.mark.parametrize(
    "case",
    [
        "identical",
        "few pixels",
        "a region",
        "everything",
        "alpha only",
        "masked",
        "masked identical inside",
        "shifted a pixel",
        "brightened a little",
        "smaller than the window",
        "three channels",
        "a spot in the middle",
    ],
)
def test_the_rgba8_path_gives_the_general_paths_figures(case):
    # compare() takes a path for two RGBA8 frames that works on the differing pixels alone;
    # its every figure must be the general (whole-frame) path's.
    from vc10.compare.general import compare_general

    rng = np.random.default_rng(7)
    a = rng.integers(0, 256, (90, 120, 4), dtype=np.uint8)
    b = a.copy()
    mask = None
    if case == "few pixels":
        idx = rng.choice(a.shape[0] * a.shape[1], 40, replace=False)
        b.reshape(-1, 4)[idx, :3] = rng.integers(0, 256, (40, 3))
    elif case == "a region":
        b[30:60, 50:90, :3] = np.clip(b[30:60, 50:90, :3].astype(int) + 30, 0, 255)
    elif case == "everything":
        b = rng.integers(0, 256, a.shape, dtype=np.uint8)
    elif case == "alpha only":
        b[10, 10, 3] = 0
    elif case == "shifted a pixel":  # dense, most within the threshold: the sky turned a little
        a = np.repeat(np.repeat(a[:45, :60], 2, axis=0), 2, axis=1)
        b = np.roll(a, 1, axis=1)
        b[..., 3] = a[..., 3]
    elif case == "brightened a little":  # every pixel differs, none by much: the local shift's case
        b[..., :3] = np.clip(a[..., :3].astype(int) + rng.integers(-3, 6, a[..., :3].shape), 0, 255)
    elif case == "a spot in the middle":  # sparse, its best squares whole inside the frame
        a = rng.integers(0, 256, (200, 240, 4), dtype=np.uint8)
        b = a.copy()
        b[90:100, 110:125, :3] = np.clip(a[90:100, 110:125, :3].astype(int) + 40, 0, 255)
    elif case == "smaller than the window":
        a, b = a[:10, :12], rng.integers(0, 256, (10, 12, 4), dtype=np.uint8)
    elif case == "three channels":
        a, b = a[..., :3], np.clip(a[..., :3].astype(int) + rng.integers(-40, 40, a[..., :3].shape), 0, 255)
        b = b.astype(np.uint8)
    elif case.startswith("masked"):
        b[20:70, 0:40, :3] = 255 - b[20:70, 0:40, :3]
        mask = np.zeros(a.shape[:2], bool)
        mask[10:80, 20:100] = True
        if case == "masked identical inside":
            mask[:] = False
            mask[75:, 100:] = True
    for tol in (Tolerance(), Tolerance(threshold=8.0, window=0), Tolerance(window=2, local_window=9)):
        fast, slow = compare(a, b, tol, mask=mask), compare_general(a, b, tol, mask=mask)
        assert fast == slow, (case, fast, slow)


@pytest.mark.parametrize("dense", [True, False])
def test_the_local_shifts_thread_hands_back_its_error(monkeypatch, dense):
    # The local shift runs in a thread beside the other figures: a failure there must reach
    # the caller as itself, not as a figure of 0 (which would pass a frame unseen).
    from vc10.compare import rgba8

    def broken(*args):
        raise FloatingPointError("the local shift's own failure")

    monkeypatch.setattr(rgba8, "_local_shift_integral" if dense else "_local_shift_sparse", broken)
    rng = np.random.default_rng(3)
    a = rng.integers(0, 256, (60, 80, 4), dtype=np.uint8)
    b = rng.integers(0, 256, a.shape, dtype=np.uint8) if dense else a.copy()
    b[5, 5, 0] ^= 1
    with pytest.raises(FloatingPointError, match="own failure"):
        compare(a, b)
    assert compare(a, b, Tolerance(max_local_shift=float("inf"))).local_shift == 0.0  # not asked: not run


def test_one_table_holds_every_limited_metric():
    """Every `max_*` limit of a Tolerance has its row in LIMITS, naming a Comparison field; the
    verdict, the reasons and the grader's closeness all read that row."""
    from dataclasses import fields

    from vc10.compare.general import Comparison
    from vc10.compare.tolerance import LIMITS, Tolerance

    limits = {f.name for f in fields(Tolerance) if f.name.startswith("max_")}
    assert {lim.limit for lim in LIMITS} == limits
    assert {lim.metric for lim in LIMITS} <= {f.name for f in fields(Comparison)}
    tol = Tolerance()
    for lim in LIMITS:
        assert lim.passes((0.0, 0.0, 0.0) if lim.metric == "mean_shift" else 0.0, tol)
    shift = next(lim for lim in LIMITS if lim.metric == "mean_shift")
    assert not shift.passes((0.0, float("nan"), 0.0), tol) and not shift.passes((float("nan"), 0.0, 0.0), tol)


def _worst_crop_brute(expected, obtained, size=(320, 240), window=15):
    """The crop as the report chose it before (the whole frame's float64 means), by loops."""
    scale = 255.0 if expected.dtype != np.uint8 else 1.0
    signed = (obtained.astype(np.float64) - expected.astype(np.float64))[..., :3] * scale
    d = np.abs(np.nan_to_num(signed, posinf=255, neginf=255))
    h, w = d.shape[:2]
    r = window // 2
    m = np.array(
        [
            [d[max(0, i - r) : i + r + 1, max(0, j - r) : j + r + 1].reshape(-1, 3).mean(0).max() for j in range(w)]
            for i in range(h)
        ]
    )
    y, x = np.unravel_index(int(np.argmax(m)), m.shape)
    cw, ch = size
    x0, y0 = int(np.clip(x - cw // 2, 0, max(0, w - cw))), int(np.clip(y - ch // 2, 0, max(0, h - ch)))
    return (x0, y0, min(cw, w), min(ch, h))


@pytest.mark.parametrize(
    "case", ["none", "one pixel", "corner", "two equal", "sparse", "dense", "alpha only", "flipped", "rgb", "float nan"]
)
def test_the_reports_crop_is_the_worst_square_of_the_whole_frame(case):
    """The crop sums only near the differing pixels (RGBA8): the same window as the whole
    frame's means give, ties (the first worst square, row by row) and the frame's edges included."""
    from vc10.compare.artifacts import worst_crop

    rng = np.random.default_rng(len(case))
    h, w = 60, 80
    exp = rng.integers(0, 256, (h, w, 4)).astype(np.uint8)
    got = exp.copy()
    if case == "one pixel":
        got[30, 50, 1] ^= 0x40
    elif case == "corner":
        got[0:3, 77:80, :3] = 255 - got[0:3, 77:80, :3]
    elif case == "two equal":  # the same difference twice: the first (upper) one wins
        exp[10, 20, 0] = exp[40, 60, 0] = 100
        got[10, 20, 0], got[40, 60, 0] = 116, 84
    elif case == "sparse":
        for _ in range(5):
            got[rng.integers(h), rng.integers(w), rng.integers(3)] = rng.integers(256)
    elif case == "dense":
        got = rng.integers(0, 256, (h, w, 4)).astype(np.uint8)
    elif case == "alpha only":  # the crop looks at colour: no difference, the first window
        got[..., 3] = 255 - got[..., 3]
    elif case in ("flipped", "rgb"):  # views, not contiguous RGBA: the other way to find differences
        got[20:23, 30:40, 2] ^= 0x80
        exp, got = (exp[:, ::-1], got[:, ::-1]) if case == "flipped" else (exp[..., :3], got[..., :3])
    elif case == "float nan":
        exp = rng.random((h, w, 4)).astype(np.float32)
        got = exp.copy()
        got[5, 5, 0], got[50, 70, 2] = np.nan, np.inf
    size = (32, 24)
    e, o, box = worst_crop(exp, got, size)
    assert box == _worst_crop_brute(exp, got, size)
    assert e.shape[:2] == o.shape[:2] == (24, 32) and np.array_equal(e, exp[box[1] : box[1] + 24, box[0] : box[0] + 32])
    if case == "alpha only":
        assert box == (0, 0, 32, 24)
