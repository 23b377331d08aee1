"""The disk cache of decoded assets: hits, invalidation, damage, and frames identical to a cold render."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import vc10
from vc10.core.diskcache import AssetCache, default_root, mesa_shader_cache_env
from vc10.core.gpu import ResourceCache


def _arrays(calls: list[int]):
    def build():
        calls.append(1)
        return {"a": np.arange(12, dtype=np.int32).reshape(3, 4)}

    return build


def test_a_hit_needs_no_build_and_an_edited_input_is_a_miss(tmp_path):
    src = tmp_path / "in.txt"
    src.write_text("one")
    cache, calls = AssetCache(tmp_path / "cache"), []
    first = cache.arrays("k", [src], "p", _arrays(calls))
    again = AssetCache(tmp_path / "cache").arrays("k", [src], "p", _arrays(calls))  # a new process, say
    assert len(calls) == 1 and np.array_equal(first["a"], again["a"])
    src.write_text("two")
    AssetCache(tmp_path / "cache").arrays("k", [src], "p", _arrays(calls))
    assert len(calls) == 2  # content changed: another key
    AssetCache(tmp_path / "cache").arrays("k", [src], "other params", _arrays(calls))
    assert len(calls) == 3


def test_a_large_inputs_digest_is_kept_and_an_edit_that_keeps_size_and_mtime_is_still_seen(tmp_path, monkeypatch):
    src = tmp_path / "texture.bin"
    src.write_bytes(b"a" * 300_000)  # above INDEXED_BYTES: its digest goes to digests.json
    calls: list[int] = []
    AssetCache(tmp_path / "cache").arrays("k", [src], "", _arrays(calls))
    import hashlib

    real = hashlib.sha256
    hashed: list[int] = []
    monkeypatch.setattr(hashlib, "sha256", lambda *a: hashed.append(1) or real(*a))
    AssetCache(tmp_path / "cache").arrays("k", [src], "", _arrays(calls))  # a new process, say
    assert calls == [1] and hashed == [1]  # the key's own hash only: the file was not read again
    st = src.stat()
    src.write_bytes(b"b" * 300_000)  # same size, and the old mtime put back
    os.utime(src, ns=(st.st_atime_ns, st.st_mtime_ns))
    AssetCache(tmp_path / "cache").arrays("k", [src], "", _arrays(calls))
    assert calls == [1, 1]  # the ctime moved: hashed again, a new key, built again


def test_a_large_entry_is_checked_once_while_its_file_is_unchanged(tmp_path, monkeypatch):
    # The CRC of a large entry (a mip chain: 33 MB) is known as it is written, or computed on
    # its first read, and computed again only when the file has changed since: a byte flipped in
    # place with the old mtime put back still changes the ctime, and the entry is rebuilt.
    import zlib

    src = tmp_path / "in.txt"
    src.write_text("x")
    big = np.arange(300_000, dtype=np.int32)  # 1.2 MB: above INDEXED_BYTES

    def build():
        calls.append(1)
        return {"a": big}

    calls: list[int] = []
    AssetCache(tmp_path / "cache").arrays("k", [src], "", build)
    real = zlib.crc32
    checked: list[int] = []
    monkeypatch.setattr(zlib, "crc32", lambda data, *a: checked.append(len(data)) or real(data, *a))
    AssetCache(tmp_path / "cache").arrays("k", [src], "", build)  # as written: known good
    assert calls == [1] and checked == []
    (tmp_path / "cache" / "verified.json").unlink()  # unknown: checked on its read, and recorded
    AssetCache(tmp_path / "cache").arrays("k", [src], "", build)
    assert calls == [1] and checked == [big.nbytes]
    again = AssetCache(tmp_path / "cache").arrays("k", [src], "", build)  # unchanged: trusted
    assert calls == [1] and checked == [big.nbytes] and np.array_equal(again["a"], big)
    entry = next((tmp_path / "cache" / "assets").glob("*.arr"))
    st = entry.stat()
    data = bytearray(entry.read_bytes())
    data[-1000] ^= 0xFF  # inside the payload, same size
    with open(entry, "r+b") as fh:  # in place: the same inode
        fh.write(data)
    os.utime(entry, ns=(st.st_atime_ns, st.st_mtime_ns))
    fresh = AssetCache(tmp_path / "cache")
    out = fresh.arrays("k", [src], "", build)
    assert calls == [1, 1] and fresh.rebuilt == 1 and np.array_equal(out["a"], big)


@pytest.mark.parametrize("damage", ["truncate", "flip a byte", "garbage"])
def test_a_damaged_entry_is_rebuilt_never_used(tmp_path, damage):
    src = tmp_path / "in.txt"
    src.write_text("x")
    cache, calls = AssetCache(tmp_path / "cache"), []
    cache.arrays("k", [src], "", _arrays(calls))
    entry = next((tmp_path / "cache" / "assets").glob("*.arr"))
    data = bytearray(entry.read_bytes())
    if damage == "truncate":
        data = data[: len(data) // 2]
    elif damage == "flip a byte":
        i = data.find(np.arange(12, dtype=np.int32).tobytes())
        data[i + 5] ^= 0xFF  # inside the array's payload: still a valid zip
    else:
        data = bytearray(b"not a zip at all")
    entry.write_bytes(bytes(data))
    fresh = AssetCache(tmp_path / "cache")
    out = fresh.arrays("k", [src], "", _arrays(calls))
    assert len(calls) == 2 and fresh.rebuilt == 1
    assert np.array_equal(out["a"], np.arange(12).reshape(3, 4))


def test_the_cached_course_assets_render_the_same_pixels(ctx, tmp_path, exercise):
    scene = vc10.course_scene(exercise, size=(240, 180))
    cold = vc10.Renderer(ctx, ResourceCache(ctx))
    reference = cold.render(scene, 3.0)
    cold.cache.release()
    for run in ("fills the cache", "reads it: mip levels uploaded, no build"):
        cache = ResourceCache(ctx, AssetCache(tmp_path / "cache"))
        frame = vc10.Renderer(ctx, cache).render(scene, 3.0)
        np.testing.assert_array_equal(frame, reference, err_msg=run)
        if run.startswith("reads"):
            assert cache.created["mip levels uploaded"] == 1 and cache.disk.misses == 0, cache.created
        cache.release()
    kinds = sorted(p.name.rsplit("-", 1)[0] for p in (tmp_path / "cache" / "assets").glob("*.arr"))
    assert kinds == ["cube-faces", "cube-mips", "mesh", "obj", "rgba8", "rgba8"]


def test_concurrent_writers_leave_one_valid_entry(tmp_path):
    src = tmp_path / "in.txt"
    src.write_text("x")
    code = (
        "import sys, numpy as np; from pathlib import Path; from vc10.core.diskcache import AssetCache\n"
        f"c = AssetCache(Path({str(tmp_path / 'cache')!r}))\n"
        f"[c._write(c.path('k', c.key('k', [Path({str(src)!r})], '')), {{'a': np.full((512, 512), 7)}}) for _ in range(20)]\n"
    )
    procs = [subprocess.Popen([sys.executable, "-c", code]) for _ in range(3)]
    assert all(p.wait(timeout=120) == 0 for p in procs)
    files = list((tmp_path / "cache" / "assets").iterdir())
    assert len(files) == 1 and files[0].suffix == ".arr"  # no temporary file left
    calls: list[int] = []
    out = AssetCache(tmp_path / "cache").arrays("k", [src], "", _arrays(calls))
    assert calls == [] and (out["a"] == 7).all()


def test_where_the_cache_lives(monkeypatch, tmp_path):
    monkeypatch.delenv("VC10_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert default_root() == tmp_path / "vc10"
    monkeypatch.setenv("VC10_CACHE_DIR", str(tmp_path / "mine"))
    assert default_root() == tmp_path / "mine"
    monkeypatch.setenv("VC10_NO_CACHE", "1")
    assert default_root() is None and mesa_shader_cache_env(None) == {}
    assert mesa_shader_cache_env(tmp_path)["MESA_SHADER_CACHE_DIR"] == str(tmp_path / "mesa")


@pytest.mark.gl
def test_grade_no_cache_writes_nothing(tmp_path):
    env = {**os.environ, "VC10_CACHE_DIR": str(tmp_path / "cache")}
    sub = Path(__file__).parent / "submissions" / "ok_shader_only.js"
    r = subprocess.run(
        [sys.executable, "-m", "vc10.cli", "grade", str(sub), "--no-cache", "--out", str(tmp_path / "r.json")],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    assert not (tmp_path / "cache").exists()
    r = subprocess.run(
        [sys.executable, "-m", "vc10.cli", "grade", str(sub), "--out", str(tmp_path / "r.json")],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert r.returncode == 0 and list((tmp_path / "cache" / "assets").glob("obj-*.arr"))
    shutil.rmtree(tmp_path / "cache")


def test_a_cache_this_account_cannot_read_is_a_miss(tmp_path, monkeypatch):
    src = tmp_path / "in.txt"
    src.write_text("x")
    cache, calls = AssetCache(tmp_path / "cache"), []
    cache.arrays("k", [src], "", _arrays(calls))

    real_stat = os.stat

    def denied(path, *a, **k):  # another account's 0700 folder: its entries cannot even be looked at
        if "assets" in Path(path).parts:
            raise PermissionError(13, "Permission denied", str(path))
        return real_stat(path, *a, **k)

    monkeypatch.setattr(os, "stat", denied)
    out = AssetCache(tmp_path / "cache").arrays("k", [src], "", _arrays(calls))
    assert len(calls) == 2 and (out["a"] == np.arange(12).reshape(3, 4)).all()


def test_the_exercise_fingerprint_is_the_same_in_every_process():
    # sets inside the exercise (required names, ...) iterate in a per-process order: a key
    # built from their repr would miss in every new grading child
    code = "from vc10.core.framecache import exercise_fingerprint as f; from vc10.exercise.lighting import LIGHTING as L; print(f(L))"
    prints = {
        subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, env={**os.environ, "PYTHONHASHSEED": seed}
        ).stdout.strip()
        for seed in ("1", "2", "3")
    }
    assert len(prints) == 1 and len(next(iter(prints))) == 64, prints


def test_a_cached_frame_is_found_again_and_missed_when_any_input_changes(renderer, tmp_path):
    from vc10.core.framecache import cached_arrays
    from vc10.core.render import RenderOptions
    from vc10.core.resources import shader_path

    frag = tmp_path / "solution.frag"
    frag.write_text(shader_path("solution.frag").read_text())
    scene = vc10.default_scene(size=(64, 48), fragment_shader=frag)
    disk, built = AssetCache(tmp_path / "cache"), []

    def get(sc, t, stored="rgba8"):
        def build():
            built.append((t, stored))
            return {"rgba8": np.asarray(renderer.render(sc, t))}

        return cached_arrays(renderer, disk, sc, t, RenderOptions(), build, stored)["rgba8"]

    first = get(scene, 3.0)
    again = get(scene, 3.0)
    assert len(built) == 1 and np.array_equal(first, again)
    get(scene, 6.3)  # another time
    get(scene.with_(size=(32, 24)), 3.0)  # another field of the scene
    get(scene, 3.0, "rgba8, another form")  # what the caller stores
    frag.write_text(frag.read_text() + "\n// edited\n")
    get(scene, 3.0)  # an input's bytes
    assert len(built) == 5, built
