"""The sensor model's compiled kernels equal their plain numpy references, bit for bit."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

from transgrasp_env.sensors import kernels
from transgrasp_env.sensors.noise_fields import NORMAL_QUANTILES

SENSORS = Path(kernels.__file__).parent
# (height, width): one pixel, one row, one column, odd sizes (half 2×2 blocks), a VGA frame
SHAPES = [(1, 1), (1, 7), (9, 1), (5, 8), (13, 17), (480, 640)]
EMPTY = [(0, 5), (4, 0), (0, 0)]


def assert_identical(compiled: np.ndarray, reference: np.ndarray) -> None:
    assert compiled.dtype == reference.dtype and compiled.shape == reference.shape
    np.testing.assert_array_equal(compiled, reference)  # NaN where the other has NaN


def depth_image(rng: np.random.Generator, shape: tuple[int, int]) -> np.ndarray:
    """float32 metres with NaN (no surface), 0, inf and out-of-range depths mixed in."""
    depth = rng.uniform(0.2, 6.0, shape).astype(np.float32)
    for value, share in ((np.nan, 0.1), (0.0, 0.01), (np.inf, 0.01), (150.0, 0.02)):
        depth[rng.random(shape) < share] = value
    if depth.size:
        depth[rng.random(shape[0]) < 0.5, 0] = np.nan  # nothing seen at the image's edge
    return depth


@pytest.mark.parametrize("shape", SHAPES + EMPTY)
@pytest.mark.parametrize("seed", [0, 1])
def test_disparity_readings_equals_its_reference(shape, seed: int) -> None:
    rng = np.random.default_rng(seed)
    depth = depth_image(rng, shape)
    draws = rng.integers(0, 65536, depth.size).astype(np.uint16)
    max_steps = int(rng.integers(1, 800))
    with np.errstate(divide="ignore"):
        readings = np.float32(348.0) / np.arange(max_steps + 1, dtype=np.float32)
    readings[rng.random(len(readings)) < 0.2] = np.nan
    args = (depth, draws, NORMAL_QUANTILES, np.float32(rng.uniform(0, 2)),
            np.float32(rng.uniform(10, 400)), max_steps, readings)
    assert_identical(kernels.disparity_readings(*args),
                     kernels.disparity_readings_reference(*args))


@pytest.mark.parametrize("shape", SHAPES + EMPTY)
@pytest.mark.parametrize("seed", [0, 1])
def test_projector_shadow_rows_equals_its_reference(shape, seed: int) -> None:
    rng = np.random.default_rng(seed)
    depth = depth_image(rng, shape)
    if depth.size:  # a near box before a far wall: a real shadow to find
        depth[:, shape[1] // 3:shape[1] // 2] = 0.7
    args = (depth, np.float32(rng.uniform(1, 60)), np.float32(rng.uniform(0, 1)))
    shadow = kernels.projector_shadow_rows(*args)
    assert_identical(shadow, kernels.projector_shadow_rows_reference(*args))
    assert shadow.dtype == bool


@pytest.mark.parametrize("shape", SHAPES + EMPTY)
@pytest.mark.parametrize("seed", [0, 1])
def test_add_sensor_noise_equals_its_reference(shape, seed: int) -> None:
    rng = np.random.default_rng(seed)
    rgb = rng.integers(0, 256, (*shape, 3)).astype(np.uint8)
    rgb[rng.random(shape) < 0.1] = (0, 255, 128)  # saturation both ways
    draws = rng.integers(0, 65536, ((shape[0] + 1) // 2) * ((shape[1] + 1) // 2) * 3
                         ).astype(np.uint16)
    levels = np.clip(np.rint(NORMAL_QUANTILES * np.float32(rng.uniform(0, 80))),
                     -255, 255).astype(np.int16)
    assert_identical(kernels.add_sensor_noise(rgb, draws, levels),
                     kernels.add_sensor_noise_reference(rgb, draws, levels))


def glass_inputs(rng: np.random.Generator, count: int, lamps: int):
    """Glass pixels in front of the camera, unit normals mostly facing it (some NaN)."""
    points = np.column_stack([rng.uniform(-0.5, 0.5, (count, 2)),
                              rng.uniform(0.4, 2.0, count)]).astype(np.float32)
    normals = -points / np.linalg.norm(points, axis=1, keepdims=True)
    normals += rng.normal(0, 0.4, normals.shape).astype(np.float32)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    normals[rng.random(count) < 0.1] = np.nan
    normals = normals.astype(np.float32)
    # lamps placed where some pixels mirror them: highlights above the cutoff
    mirrored = points[:lamps] + 2.0 * normals[:lamps] if count >= lamps else np.zeros((0, 3))
    lamp_positions = np.concatenate([np.nan_to_num(mirrored, nan=1.0),
                                     rng.uniform(-3, 3, (lamps - len(mirrored), 3))]
                                    ).astype(np.float32)
    lamp_specular = rng.uniform(0, 1, (lamps, 3)).astype(np.float32)
    up = np.array([0.0, -0.8, -0.6], np.float32)
    return points, normals, lamp_positions, lamp_specular, up


@pytest.mark.parametrize("count, lamps", [(0, 3), (1, 1), (37, 0), (500, 2), (20000, 4)])
@pytest.mark.parametrize("seed", [0, 1])
def test_glass_reflections_equal_their_reference(count: int, lamps: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    points, normals, lamp_positions, lamp_specular, up = glass_inputs(rng, count, lamps)
    image = rng.integers(0, 256, (count + 10, 3)).astype(np.uint8)
    pixels = rng.permutation(len(image))[:count]  # distinct pixels of the image
    which = np.flatnonzero(rng.random(count) < 0.8)  # the glass among them
    exponent = 200.0
    args = (pixels, points, normals, which, lamp_positions, lamp_specular, up, 0.04, exponent,
            60.0, 1e-3 ** (1.0 / exponent), np.array([-1.0, -0.2, 0.2, 1.0]),
            np.array([110.0, 150.0, 170.0, 500.0]))
    compiled, reference = image.copy(), image.copy()
    kernels.glass_reflections(compiled, *args)
    kernels.glass_reflections_reference(reference, *args)
    assert_identical(compiled, reference)
    if count >= 500:
        assert np.any(compiled == 255) and not np.array_equal(compiled, image)


@pytest.mark.parametrize("shape, count", [((48, 64), 0), ((48, 64), 500), ((1, 7), 7),
                                          ((120, 160), 5000)])
@pytest.mark.parametrize("seed", [0, 1])
def test_surface_normals_and_incidence_equal_their_references(shape, count, seed) -> None:
    rng = np.random.default_rng(seed)
    depth = rng.uniform(0.4, 3.0, shape).astype(np.float32)
    depth[rng.random(shape) < 0.05] = np.nan
    K = np.array([[80.0, 0, shape[1] / 2 - 0.5], [0, 81.0, shape[0] / 2 - 0.5], [0, 0, 1]])
    flat = rng.integers(0, depth.size, count)  # border pixels included, repeats too
    rows, cols = np.divmod(flat, shape[1])
    points, normals = kernels.surface_normals(depth, K, rows, cols)
    ref_points, ref_normals = kernels.surface_normals_reference(depth, K, rows, cols)
    assert_identical(points, ref_points)
    assert_identical(normals, ref_normals)
    assert_identical(kernels.incidence_cosine(points, normals),
                     kernels.incidence_cosine_reference(points, normals))
    if count:  # a flat wall facing the camera has the normal (0, 0, -1)
        flat_wall = np.full(shape, 1.5, np.float32)
        _, facing = kernels.surface_normals(flat_wall, K, rows, cols)
        centre = (np.abs(cols - K[0, 2]) < 2) & (np.abs(rows - K[1, 2]) < 2)
        np.testing.assert_allclose(facing[centre], np.tile([0.0, 0.0, -1.0], (int(centre.sum()), 1)),
                                   atol=1e-6)


def test_every_compiled_kernel_has_a_reference_and_numba_stays_in_kernels_py() -> None:
    public = [name for name in vars(kernels) if not name.startswith("_")
              and callable(getattr(kernels, name)) and getattr(kernels, name).__module__
              == kernels.__name__]
    compiled = [name for name in public if not name.endswith("_reference")]
    assert compiled and all(f"{name}_reference" in public for name in compiled)
    for path in SENSORS.glob("*.py"):
        imports = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                imports |= {alias.name.split(".")[0] for alias in node.names}
            elif isinstance(node, ast.ImportFrom) and node.module:
                imports.add(node.module.split(".")[0])
        assert ("numba" in imports) == (path.name == "kernels.py"), path.name
