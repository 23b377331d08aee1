"""A content-addressed cache of decoded assets on disk: parsed meshes, decoded textures, mip chains.

Grading starts a fresh child per submission, and the course's assets cost about a second to decode
each time (the OBJ parse, eight 1024x1024 PNGs, the cube map's mipmaps). Entries are keyed by
what produced them: vc10's version, the kind and parameters of the entry, and the sha256 of every
input file's bytes, so an edited input (or a new vc10) never finds a stale entry.

An entry is one ``.arr`` file: a small JSON header (names, dtypes, shapes, offsets, the payload's
size and CRC-32) and the arrays' raw bytes, 64-byte aligned. A read maps the file and hands out
read-only views of it: no decompression, no copy (the GL upload reads the page cache directly,
and concurrent children share the pages). The size is checked against the header on every read,
and the CRC-32 (zlib's: 11-30 ms for the course's 33 MB mip chain on this machine, where BLAKE2
took 47 ms) once for each version of the file: a large entry (``INDEXED_BYTES``) as written, or
whose CRC matched on a read, is recorded in ``verified.json`` with its size, mtime, ctime and inode, and while
those are unchanged (a write changes the ctime, which cannot be set back by hand) it is not
checked again, as ``digests.json`` trusts a large input's stat (a warm grade read 55 MB of
entries, 30-70 ms of CRC, every time). A truncated or corrupted entry is rebuilt, never used.
Entries are written to a
temporary name and renamed (atomic: concurrent ``grade-batch`` children race harmlessly, the last
rename wins with identical content).

Where: ``$VC10_CACHE_DIR``, else ``$XDG_CACHE_HOME/vc10``, else ``~/.cache/vc10``; the CLI's
``--no-cache`` (or ``VC10_NO_CACHE=1``) turns it off. Mesa's own shader cache is pointed at
``<cache>/mesa`` (:func:`mesa_shader_cache_env`), so the reference and known-mistake programs
compile once across children too.
"""

from __future__ import annotations

import hashlib
import json
import mmap
import os
import struct
import zlib
from collections.abc import Callable, Sequence
from pathlib import Path
from stat import S_ISREG
from typing import TYPE_CHECKING, Any, BinaryIO

from vc10.core.atomic import write_atomic

if TYPE_CHECKING:  # the parent of `vc10 grade` asks only for default_root: no numpy there
    import numpy as np

INDEXED_BYTES = 256 * 1024
"""Inputs this large have their digest kept across processes (a shader or a hand-in is hashed
each time: small, and written to a new scratch path by every grade)."""
MAGIC = b"VC10ARR\x01"
SUFFIX = ".arr"
ALIGN = 64


def default_root() -> Path | None:
    """The cache folder users expect, or None when caching is turned off."""
    if os.environ.get("VC10_NO_CACHE") == "1":
        return None
    if os.environ.get("VC10_CACHE_DIR"):
        return Path(os.environ["VC10_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "vc10"


def mesa_shader_cache_env(root: Path | None) -> dict[str, str]:
    """Environment for a process about to make a GL context: Mesa's on-disk shader cache in a
    folder vc10 owns (set before the context is made; Mesa reads it once)."""
    if root is None:
        return {}
    try:
        (root / "mesa").mkdir(parents=True, exist_ok=True)  # Mesa makes the last folder only
    except OSError:
        return {}  # an unwritable cache: Mesa keeps its own default
    return {"MESA_SHADER_CACHE_DIR": str(root / "mesa"), "MESA_SHADER_CACHE_DISABLE": "false"}


class AssetCache:
    """Arrays built from input files, stored under ``root/assets`` by content."""

    def __init__(self, root: Path) -> None:
        self.root = Path(root)
        self._file_digests: dict[tuple[str, int, int], str] = {}
        self._index: dict[str, Any] | None = None  # digests.json: large inputs' digests by stat
        self._verified: dict[str, Any] | None = None  # verified.json: large entries' CRCs by stat
        self.hits = 0
        self.misses = 0
        self.rebuilt = 0  # entries found damaged and built again

    def file_digest(self, path: Path) -> str:
        """sha256 of a file's bytes, remembered per path, size and times within this process; a
        large one (an asset: a texture, the mesh) also across processes, in ``digests.json``,
        while its path, size, mtime, ctime and inode are unchanged (as git's index trusts a
        file's stat; ctime cannot be set back by hand)."""
        st = path.stat()
        resolved = str(path.resolve())
        key = (resolved, st.st_size, st.st_mtime_ns)
        if key in self._file_digests:
            return self._file_digests[key]
        stamp = [st.st_size, st.st_mtime_ns, st.st_ctime_ns, st.st_ino]
        index = self._digest_index()
        known = index.get(resolved)
        if isinstance(known, list) and known[:4] == stamp and isinstance(known[4], str):
            digest = known[4]
        else:
            digest = hashlib.sha256(path.read_bytes()).hexdigest()
            if st.st_size >= INDEXED_BYTES:
                index[resolved] = [*stamp, digest]
                try:
                    write_atomic(self.root / "digests.json", json.dumps(index))
                except OSError:
                    pass  # a read-only cache: hashed again next time
        self._file_digests[key] = digest
        return digest

    def _digest_index(self) -> dict[str, Any]:
        if self._index is None:
            self._index = self._load_index("digests.json")
        return self._index

    def _verified_index(self) -> dict[str, Any]:
        if self._verified is None:
            self._verified = self._load_index("verified.json")
        return self._verified

    def _load_index(self, name: str) -> dict[str, Any]:
        try:
            loaded = json.loads((self.root / name).read_text(encoding="utf-8"))
            return loaded if isinstance(loaded, dict) else {}
        except (OSError, ValueError):
            return {}

    def key(self, kind: str, inputs: Sequence[Path], params: str = "") -> str:
        from vc10 import __version__

        h = hashlib.sha256(f"vc10 {__version__}\0{kind}\0{params}".encode())
        for path in inputs:
            h.update(b"\0" + self.file_digest(path).encode())
        return h.hexdigest()[:40]

    def path(self, kind: str, key: str) -> Path:
        return self.root / "assets" / f"{kind}-{key}{SUFFIX}"

    def get(self, kind: str, inputs: Sequence[Path], params: str) -> dict[str, np.ndarray] | None:
        """The stored arrays for (kind, inputs, params), or None (missing, damaged, unreadable)."""
        try:
            found = self._read(self.path(kind, self.key(kind, inputs, params)))
        except OSError:
            found = None  # an input is unreadable: the loader says what is wrong
        if found is None:
            self.misses += 1
        else:
            self.hits += 1
        return found

    def put(self, kind: str, inputs: Sequence[Path], params: str, arrays: dict[str, np.ndarray]) -> None:
        try:
            path = self.path(kind, self.key(kind, inputs, params))
        except OSError:
            return
        self._write(path, arrays)

    def arrays(
        self, kind: str, inputs: Sequence[Path], params: str, build: Callable[[], dict[str, np.ndarray]]
    ) -> dict[str, np.ndarray]:
        """The cached arrays for (kind, inputs, params), built and stored on a miss."""
        found = self.get(kind, inputs, params)
        if found is not None:
            return found
        arrays = build()
        self.put(kind, inputs, params, arrays)
        return arrays

    def _read(self, path: Path) -> dict[str, np.ndarray] | None:
        try:
            st = os.stat(path)
        except OSError:
            return None  # missing, or a cache this account may not read (another user's): a miss
        if not S_ISREG(st.st_mode):
            return None
        stamp = [st.st_size, st.st_mtime_ns, st.st_ctime_ns, st.st_ino]
        known = self._verified_index().get(path.name)
        trusted = known[4] if isinstance(known, list) and len(known) == 5 and known[:4] == stamp else None
        trusted = trusted if isinstance(trusted, int) else None  # a damaged index: checked again
        try:
            found = read_entry(path, trusted)
            if found is not None:
                arrays, crc = found
                if crc != trusted and st.st_size >= INDEXED_BYTES:  # checked now: not again while unchanged
                    self._verify(path, st, crc)
                return arrays
        except PermissionError:
            return None
        except OSError:
            pass
        self.rebuilt += 1
        try:
            path.unlink(missing_ok=True)
        except OSError:
            pass
        return None

    def _write(self, path: Path, arrays: dict[str, np.ndarray]) -> None:
        crcs: list[int] = []
        try:
            write_atomic(path, lambda fh: crcs.append(write_entry(fh, arrays)))
            st = os.stat(path)
        except OSError:
            return  # a read-only or full disk: the cache is an optimisation, never a failure
        if st.st_size >= INDEXED_BYTES:  # known good as written: its first read need not check it
            self._verify(path, st, crcs[0])

    def _verify(self, path: Path, st: os.stat_result, crc: int) -> None:
        """Record that ``path`` had CRC ``crc`` at this stat (``verified.json``)."""
        self._verified_index()[path.name] = [st.st_size, st.st_mtime_ns, st.st_ctime_ns, st.st_ino, crc]
        try:
            write_atomic(self.root / "verified.json", json.dumps(self._verified_index()))
        except OSError:
            pass  # a read-only cache: checked again next time


def write_entry(fh: BinaryIO, arrays: dict[str, np.ndarray]) -> int:
    """One entry: MAGIC, the header's length (uint32, little-endian), the JSON header, then each
    array's C-order bytes at a 64-byte aligned offset of the payload. Returns the payload's CRC-32."""
    import numpy as np

    chunks: list[memoryview] = []  # each array's bytes, then its padding
    table, offset = [], 0
    for name in arrays:
        a = np.require(arrays[name], requirements="C")
        table.append([name, a.dtype.str, list(a.shape), offset])
        chunks += [a.reshape(-1).view(np.uint8).data, memoryview(b"\0" * (_aligned(a.nbytes) - a.nbytes))]
        offset += _aligned(a.nbytes)
    crc = 0
    for chunk in chunks:
        crc = zlib.crc32(chunk, crc)
    head = json.dumps({"arrays": table, "size": offset, "crc32": crc}).encode()
    lead = MAGIC + struct.pack("<I", len(head)) + head
    fh.write(lead + b" " * (_aligned(len(lead)) - len(lead)))
    for chunk in chunks:
        fh.write(chunk)
    return crc


def _aligned(n: int) -> int:
    return -(-n // ALIGN) * ALIGN


def read_entry(path: Path, trusted_crc: int | None = None) -> tuple[dict[str, np.ndarray], int] | None:
    """The arrays of an entry, as read-only views of the mapped file, and its CRC-32; None if it
    is not a whole, intact entry (wrong magic, header, size or CRC). ``trusted_crc``: the CRC
    this file had when it was last checked, unchanged since (its stat says so): where the
    header still names it, the payload is not read to check it again."""
    import numpy as np

    with open(path, "rb") as fh:
        try:
            mm = mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ)
        except ValueError:
            return None  # an empty file
    try:
        if len(mm) < len(MAGIC) + 4 or mm[: len(MAGIC)] != MAGIC:
            raise ValueError("not an entry")
        (n,) = struct.unpack("<I", mm[len(MAGIC) : len(MAGIC) + 4])
        head = json.loads(bytes(mm[len(MAGIC) + 4 : len(MAGIC) + 4 + n]))
        start = _aligned(len(MAGIC) + 4 + n)
        if len(mm) != start + head["size"]:
            raise ValueError("truncated")
        crc = head["crc32"]
        if (trusted_crc is None or crc != trusted_crc) and zlib.crc32(memoryview(mm)[start:]) != crc:
            raise ValueError("damaged")
        out = {}
        for name, dtype, shape, offset in head["arrays"]:
            count = int(np.prod(shape, dtype=np.int64))
            out[name] = np.frombuffer(mm, np.dtype(dtype), count, start + offset).reshape(shape)
        return out, int(crc)  # the views keep the mapping alive; it is unmapped when the last one goes
    except (ValueError, KeyError, TypeError, UnicodeDecodeError):
        mm.close()
        return None
