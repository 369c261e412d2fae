"""Texture sets: the shipped natural images (24 + 5, disjoint) and a folder of your own."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from vbench._host.plugins import Registry
from vbench._host.textures import load_texture_set
from vbench.api import ComponentError, TextureSet
from vbench_textures.sets import HARD_CAMPUS_IMAGES


def test_training_and_test_sets_are_disjoint_natural_images(natural: TextureSet,
                                                            holdout: TextureSet) -> None:
    assert len(natural) == 24 and len(holdout) == 5
    train = {t.pixels.tobytes() for t in natural.textures}
    test = {t.pixels.tobytes() for t in holdout.textures}
    assert len(train) == 24 and not train & test
    for texture in (*natural.textures, *holdout.textures):
        pixels = texture.pixels
        assert pixels.dtype == np.float32 and pixels.shape[0] == pixels.shape[1] >= 256
        assert pixels.min() >= 0.0 and pixels.max() <= 1.0 and pixels.std() > 0.05
        assert not pixels.flags.writeable


def test_a_folder_of_images(tmp_path: Path, registry: Registry) -> None:
    rng = np.random.default_rng(0)
    Image.fromarray((rng.random((140, 160, 3)) * 255).astype(np.uint8)).save(tmp_path / "b.png")
    Image.fromarray((rng.random((150, 150)) * 255).astype(np.uint8)).save(tmp_path / "a.jpg")
    (tmp_path / "notes.txt").write_text("not an image")
    textures = load_texture_set(registry, f"folder:{tmp_path}")
    assert load_texture_set(registry, {"name": "folder", "params": {"path": str(tmp_path)}}
                            ).textures == textures.textures  # the same as a table
    assert [t.name.rsplit("/", 1)[-1] for t in textures.textures] == ["a.jpg", "b.png"]
    assert textures.textures[1].pixels.shape == (140, 140)


def test_folder_errors(tmp_path: Path, registry: Registry) -> None:
    with pytest.raises(ComponentError, match="path: required key is missing"):
        load_texture_set(registry, "folder")
    with pytest.raises(ComponentError, match="not found"):
        load_texture_set(registry, f"folder:{tmp_path / 'missing'}")
    with pytest.raises(ComponentError, match="holds no images"):
        load_texture_set(registry, f"folder:{tmp_path}")
    (tmp_path / "broken.png").write_bytes(b"not a png")
    with pytest.raises(ComponentError, match=r"cannot read texture image .*broken\.png"):
        load_texture_set(registry, f"folder:{tmp_path}")


def test_the_textured_set_is_natural_without_the_hard_five(natural: TextureSet,
                                                           registry: Registry) -> None:
    textured = load_texture_set(registry, "natural-textured")
    assert len(textured) == 19
    names = [t.name.rsplit("/", 1)[-1] for t in natural.textures]
    kept = [t.name.rsplit("/", 1)[-1] for t in textured.textures]
    assert kept == [name for name in names if name not in HARD_CAMPUS_IMAGES]
    with pytest.raises(ComponentError, match="takes no argument"):
        load_texture_set(registry, "natural-textured:x")


def test_tiny_and_flat_images_are_refused_by_name(tmp_path: Path, registry: Registry) -> None:
    Image.fromarray(np.full((300, 300), 128, np.uint8)).save(tmp_path / "flat.png")
    with pytest.raises(ComponentError, match=r"flat\.png: no contrast"):
        load_texture_set(registry, f"folder:{tmp_path}")
    (tmp_path / "flat.png").unlink()
    Image.fromarray((np.random.default_rng(0).random((2, 2)) * 255).astype(np.uint8)).save(
        tmp_path / "tiny.png")
    with pytest.raises(ComponentError, match=r"tiny\.png: 2 px on a side, smaller than"):
        load_texture_set(registry, f"folder:{tmp_path}")


def test_decoded_textures_are_kept_and_read_back_bit_for_bit(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from vbench_textures import decoded
    from vbench_textures.sets import decode_texture, load_texture

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    image = tmp_path / "noise.png"
    rng = np.random.default_rng(0)
    Image.fromarray(rng.integers(0, 256, (200, 260, 3), dtype=np.uint8)).save(image)
    first = load_texture(image).pixels
    (kept,) = decoded.cache_folder().glob("*.npy")
    second = load_texture(image).pixels
    assert second.dtype == np.float32 and np.array_equal(first, second)
    assert np.array_equal(second, decode_texture(image))
    kept.write_bytes(b"not an array")  # a damaged entry is decoded again
    assert np.array_equal(load_texture(image).pixels, first)
    Image.fromarray(rng.integers(0, 256, (200, 260, 3), dtype=np.uint8)).save(image)
    assert not np.array_equal(load_texture(image).pixels, first)  # other bytes, other entry
    assert len(list(decoded.cache_folder().glob("*.npy"))) == 2


def test_an_unwritable_cache_only_costs_the_decoding(tmp_path: Path,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    from vbench_textures.sets import load_texture

    blocker = tmp_path / "cache"
    blocker.write_text("a file where the cache folder would be")
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocker))
    image = tmp_path / "noise.png"
    Image.fromarray(np.random.default_rng(1).integers(0, 256, (150, 150), dtype=np.uint8)
                    ).save(image)
    assert load_texture(image).pixels.shape == (150, 150)
