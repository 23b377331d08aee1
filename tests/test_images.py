"""Images and cube maps: orientation, alpha, and clear errors for bad input."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from vc10.core.images import load_cubemap, load_rgba, save_png
from vc10.core.scene import CUBE_FACES
from vc10.errors import AssetError


def test_top_row_first_and_rgb_gets_alpha(tmp_path):
    img = np.zeros((3, 2, 3), np.uint8)
    img[0] = (255, 0, 0)  # top row red
    Image.fromarray(img, "RGB").save(tmp_path / "a.png")
    arr = load_rgba(tmp_path / "a.png")
    assert arr.shape == (3, 2, 4)
    assert arr[0, 0].tolist() == [255, 0, 0, 255] and arr[2, 0].tolist() == [0, 0, 0, 255]


def test_grey_and_palette_images_convert(tmp_path):
    Image.new("L", (2, 2), 128).save(tmp_path / "g.png")
    Image.new("P", (2, 2), 0).save(tmp_path / "p.png")
    assert load_rgba(tmp_path / "g.png")[0, 0].tolist() == [128, 128, 128, 255]
    assert load_rgba(tmp_path / "p.png").shape == (2, 2, 4)


def test_broken_png(tmp_path):
    (tmp_path / "b.png").write_bytes(b"\x89PNG\r\n\x1a\nthis is not a png")
    with pytest.raises(AssetError, match="b.png"):
        load_rgba(tmp_path / "b.png")


def test_truncated_png(tmp_path):
    Image.fromarray(np.random.default_rng(0).integers(0, 255, (64, 64, 3), np.uint8)).save(tmp_path / "full.png")
    data = (tmp_path / "full.png").read_bytes()
    (tmp_path / "t.png").write_bytes(data[: len(data) // 2])
    with pytest.raises(AssetError, match="truncated"):
        load_rgba(tmp_path / "t.png")


def test_decompression_bomb_is_refused_before_decoding(tmp_path):
    Image.new("RGB", (100, 100)).save(tmp_path / "big.png")
    with pytest.raises(AssetError, match="decompression bomb"):
        load_rgba(tmp_path / "big.png", max_pixels=5000)


@pytest.mark.parametrize("side", [10000, 20000])  # Pillow's warning (over 89 M pixels), its error (over 179 M)
def test_a_frame_to_compare_that_is_a_decompression_bomb_is_refused(tmp_path, side):
    """A 1-bit PNG of 20000x20000 is 48 KB: `vc10 compare` died with Pillow's traceback (exit 1)."""
    from vc10.core.images import load_frame

    Image.new("1", (side, side)).save(tmp_path / "bomb.png")
    with pytest.raises(AssetError, match="bomb.png: refused as a decompression bomb"):
        load_frame(tmp_path / "bomb.png")


def test_an_npy_frame_is_refused_by_its_header_before_it_is_read(tmp_path):
    """A .npy frame (the grading child's evidence, `vc10 compare`'s float frames) whose header
    claims more pixels than vc10 accepts is refused by its shape, not read (a sparse file of the
    size it claims: nothing is allocated); one truncated below its header's size is named."""
    from vc10.core.images import MAX_PIXELS, load_frame

    side = int(MAX_PIXELS**0.5) + 1
    with open(tmp_path / "big.npy", "wb") as fh:
        np.lib.format.write_array_header_1_0(fh, {"descr": "|u1", "fortran_order": False, "shape": (side, side, 4)})
        fh.truncate(fh.tell() + side * side * 4)
    with pytest.raises(AssetError, match=f"big.npy: {side}x{side} pixels is more than"):
        load_frame(tmp_path / "big.npy")
    with open(tmp_path / "short.npy", "wb") as fh:
        np.lib.format.write_array_header_1_0(fh, {"descr": "|u1", "fortran_order": False, "shape": (10, 10, 4)})
        fh.write(b"\0" * 40)
    with pytest.raises(AssetError, match="short.npy: not a readable .npy array"):
        load_frame(tmp_path / "short.npy")
    frame = np.arange(10 * 12 * 4, dtype=np.uint8).reshape(10, 12, 4)
    np.save(tmp_path / "ok.npy", frame)
    got = load_frame(tmp_path / "ok.npy")
    assert np.array_equal(got, frame) and not isinstance(got, np.memmap)


def test_missing_image(tmp_path):
    with pytest.raises(AssetError, match="no such image file"):
        load_rgba(tmp_path / "nothing.png")


def _cube(folder, sizes=None, skip=()):
    folder.mkdir()
    for i, name in enumerate(CUBE_FACES):
        if name in skip:
            continue
        w, h = (sizes or {}).get(name, (8, 8))
        Image.new("RGB", (w, h), (i * 40, 0, 0)).save(folder / f"{name}.png")
    return folder


def test_cubemap_order_is_px_nx_py_ny_pz_nz(tmp_path):
    cube = load_cubemap(_cube(tmp_path / "c"))
    assert [int(f[0, 0, 0]) for f in cube.faces] == [0, 40, 80, 120, 160, 200]
    assert cube.size == 8


def test_cubemap_missing_face_is_named(tmp_path):
    with pytest.raises(AssetError, match=r"missing face ny \(-Y\)"):
        load_cubemap(_cube(tmp_path / "c", skip=("ny",)))


def test_cubemap_non_square_face_is_named(tmp_path):
    with pytest.raises(AssetError, match=r"pz.png: cube face pz \(\+Z\) is 8x4"):
        load_cubemap(_cube(tmp_path / "c", sizes={"pz": (8, 4)}))


def test_cubemap_unequal_faces_are_named(tmp_path):
    with pytest.raises(AssetError, match=r"cube face nx \(-X\) is 16x16 but face px is 8x8"):
        load_cubemap(_cube(tmp_path / "c", sizes={"nx": (16, 16)}))


def test_cubemap_folder_missing(tmp_path):
    with pytest.raises(AssetError, match="no such cube-map folder"):
        load_cubemap(tmp_path / "none")


def test_save_png_is_atomic_and_keeps_old_file_on_failure(tmp_path):
    path = save_png(tmp_path / "f.png", np.zeros((2, 2, 4), np.uint8))
    before = path.read_bytes()
    with pytest.raises(Exception):
        save_png(path, np.zeros((2, 2, 7), np.uint8))  # not an RGBA frame
    assert path.read_bytes() == before
    assert not list(tmp_path.glob(".*.tmp"))
