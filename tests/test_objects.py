"""The glassware and distractor library: definition files, meshes, collision pieces, mass."""

from __future__ import annotations


import mujoco
import numpy as np
import pytest

from transgrasp_env.asset_paths import objects_dir
from transgrasp_env.objects import (
    OPTICAL_CLASSES,
    THESIS_OBJECTS,
    ObjectDefinitionError,
    collision_piece_count,
    collision_pieces,
    list_objects,
    load_object,
    mass,
    mass_properties,
    model_points,
    render_mesh,
)

NAMES = list_objects()
HOLLOW_FOR_COLLISION = {"beaker_250ml", "drinking_glass", "black_mug", "white_mug", "wine_glass", "goblet_a", "goblet_b"}


def inside_mesh(mesh, points: np.ndarray) -> np.ndarray:
    """Generalised winding number > 1/2 (no rtree needed, exact for a closed mesh)."""
    tri = mesh.triangles[None, :, :, :] - points[:, None, None, :]
    a, b, c = tri[..., 0, :], tri[..., 1, :], tri[..., 2, :]
    la, lb, lc = (np.linalg.norm(v, axis=-1) for v in (a, b, c))
    num = np.einsum("pfi,pfi->pf", a, np.cross(b, c))
    den = la * lb * lc + np.einsum("pfi,pfi->pf", a, b) * lc + np.einsum("pfi,pfi->pf", a, c) * lb
    den += np.einsum("pfi,pfi->pf", b, c) * la
    return np.abs(2 * np.arctan2(num, den).sum(axis=1) / (4 * np.pi)) > 0.5


def inside_convex(piece, points: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    offsets = points[:, None, :] - piece.triangles[None, :, 0, :]
    return (np.einsum("pfi,fi->pf", offsets, piece.face_normals) <= tol).all(axis=1)


def inside_any_piece(defn, points: np.ndarray) -> np.ndarray:
    return np.any([inside_convex(p, points) for p in collision_pieces(defn)], axis=0)


def ring_points(radius: np.ndarray, z: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    phi = rng.uniform(0, 2 * np.pi, len(z))
    return np.column_stack([radius * np.cos(phi), radius * np.sin(phi), z])


def test_every_shipped_file_loads_under_its_own_name():
    stems = sorted(p.stem for p in objects_dir().glob("*.toml"))
    assert NAMES == stems
    for name in NAMES:
        assert load_object(name).name == name
    assert set(THESIS_OBJECTS) <= set(list_objects("glass"))
    assert len(list_objects("glass")) >= 8
    for cls in OPTICAL_CLASSES[1:]:
        assert len(list_objects(cls)) >= 2, cls


@pytest.mark.parametrize("name", NAMES)
def test_render_mesh_is_watertight_and_true_to_size(name):
    defn = load_object(name)
    mesh = render_mesh(defn)
    assert mesh.is_watertight and mesh.volume > 0
    lo, hi = mesh.bounds
    assert abs(lo[2]) < 1e-9 and abs(hi[2] - defn.profile.height) < 1e-3
    radius = np.hypot(mesh.vertices[:, 0], mesh.vertices[:, 1]).max()
    assert abs(radius - defn.profile.max_radius) < 1e-3
    assert mesh.vertices.dtype == np.float64 and mesh.faces.shape[1] == 3


@pytest.mark.parametrize("name", [n for n in NAMES if load_object(n).profile.hollow])
def test_cavity_is_empty_in_render_mesh_and_collision(name):
    defn = load_object(name)
    profile = defn.profile
    z = 0.5 * (profile.cavity_from + profile.height)
    inner_r = np.interp(z, profile.inner()[:, 1], profile.inner()[:, 0])
    probes = np.array([[0.0, 0.0, z], [0.5 * inner_r, 0.0, z]])
    assert not inside_mesh(render_mesh(defn), probes).any()
    in_pieces = inside_any_piece(defn, probes)
    if name in HOLLOW_FOR_COLLISION:
        assert not in_pieces.any()
    else:  # narrow cavities are filled for collision (documented in geometry.py)
        assert in_pieces.all()


@pytest.mark.parametrize("name", NAMES)
def test_collision_pieces_are_convex_few_and_cover_the_body(name):
    defn = load_object(name)
    profile = defn.profile
    pieces = collision_pieces(defn)
    assert 1 <= len(pieces) <= 60
    assert collision_piece_count(defn) == len(pieces)
    assert all(p.is_convex for p in pieces)
    rng = np.random.default_rng(1)
    outer = profile.array()
    z_solid = np.linspace(1e-4, (profile.cavity_from if profile.hollow else profile.height) - 1e-4, 15)
    points = [ring_points(0.5 * np.interp(z_solid, outer[:, 1], outer[:, 0]), z_solid, rng)]
    if profile.hollow:
        inner = profile.inner()
        z_wall = np.linspace(profile.cavity_from + 1e-3, profile.height - 1e-3, 40)
        mid = 0.5 * (np.interp(z_wall, outer[:, 1], outer[:, 0]) + np.interp(z_wall, inner[:, 1], inner[:, 0]))
        points.append(ring_points(mid, z_wall, rng))
    points = np.vstack(points)
    assert inside_mesh(render_mesh(defn), points).all()
    assert inside_any_piece(defn, points).all()


def test_masses_are_plausible():
    masses = {name: mass(load_object(name)) for name in NAMES}
    assert 0.060 <= masses["beaker_250ml"] <= 0.180
    for name, kg in masses.items():
        low = 0.015 if load_object(name).optical_class == "glass" else 0.050
        assert low <= kg <= 0.600, (name, kg)


@pytest.mark.parametrize("name", NAMES)
def test_mass_properties_stand_upright_and_fit_the_gripper(name):
    defn = load_object(name)
    props = mass_properties(defn)
    assert props.mass == pytest.approx(mass(defn))
    assert np.abs(props.com[:2]).max() < 1e-6 and 0 < props.com[2] < defn.profile.height
    assert np.allclose(props.inertia, props.inertia.T) and np.all(np.linalg.eigvalsh(props.inertia) > 0)
    assert props.inertia[0, 0] == pytest.approx(props.inertia[1, 1], rel=1e-2)
    tip_angle = np.degrees(np.arctan2(defn.profile.base_radius, props.com[2]))
    assert tip_angle > 10.0
    assert 2 * defn.profile.max_radius <= 0.090  # PR2 gripper opens about 9 cm


@pytest.mark.parametrize("name", ["beaker_250ml", "wine_glass", "steel_can"])
def test_model_points_are_deterministic_and_on_the_outer_surface(name):
    defn = load_object(name)
    points = model_points(defn, 1000, np.random.default_rng(7))
    assert points.shape == (1000, 3)
    assert np.array_equal(points, model_points(defn, 1000, np.random.default_rng(7)))
    assert not np.array_equal(points, model_points(defn, 1000, np.random.default_rng(8)))
    outer = defn.profile.array()
    r = np.hypot(points[:, 0], points[:, 1])
    on_side = np.abs(r - np.interp(points[:, 2], outer[:, 1], outer[:, 0])) < 5e-4
    on_bottom = np.abs(points[:, 2]) < 1e-9
    on_top = np.abs(points[:, 2] - defn.profile.height) < 1e-9 if not defn.profile.hollow else False
    assert np.all(on_side | on_bottom | on_top)


VALID = """\
name = "my_vial"
optical_class = "glass"

[profile]
points = [[0.010, 0.0], [0.012, 0.002], [0.012, 0.060]]
hollow = true
wall = 0.001
"""


@pytest.mark.parametrize(
    ("old", "new", "expected"),
    [
        ('optical_class = "glass"\n', "", "optical_class: missing"),
        ('"glass"', '"glassy"', "optical_class: must be one of glass, absorber, specular, diffuse"),
        ("[0.012, 0.060]", "[0.012, 0.001]", "profile.points[2]: z must increase (got 0.001 after 0.002)"),
        ("[0.012, 0.002]", "[-0.012, 0.002]", "profile.points[1]: r must be at least 0.001 m"),
        ("wall = 0.001", "wall = 0.02", "profile.wall: must be less than the outer radius"),
        ("hollow = true", "hollow = true\nhollw = false", "profile.hollw: unknown key"),
        ('name = "my_vial"', 'name = "my_vial"\ncolour = [1, 0, 0, 1]', "colour: unknown key"),
        ("wall = 0.001\n", "", "profile.wall: missing"),
        ("[0.012, 0.060]", "[12, 60]", "looks like millimetres"),
        ('"glass"', '"absorber"', "density: missing"),
    ],
)
def test_malformed_files_name_the_file_and_field(tmp_path, old, new, expected):
    path = tmp_path / "bad_vial.toml"
    assert old in VALID
    path.write_text(VALID.replace(old, new, 1))
    with pytest.raises(ObjectDefinitionError) as info:
        load_object(path)
    assert str(info.value).startswith("bad_vial.toml: ")
    assert expected in str(info.value)
    assert isinstance(info.value, ValueError)


def test_a_user_file_loads_by_path_with_no_code_change(tmp_path):
    path = tmp_path / "my_vial.toml"
    path.write_text(VALID)
    for ref in (path, str(path)):
        defn = load_object(ref)
        assert defn.name == "my_vial" and defn.density == 2230.0 and defn.rgba[3] < 0.5
        assert render_mesh(defn).is_watertight
        assert all(p.is_convex for p in collision_pieces(defn))


def test_unknown_name_lists_the_available_ones():
    with pytest.raises(ObjectDefinitionError, match="beaker_250ml"):
        load_object("beakr_250ml")


def test_every_object_stands_still_on_a_plane_in_mujoco():
    spec = mujoco.MjSpec()
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[2, 2, 0.1])
    for i, name in enumerate(NAMES):
        defn = load_object(name)
        props = mass_properties(defn)
        body = spec.worldbody.add_body(name=name, pos=[0.2 * (i % 4), 0.2 * (i // 4), 0.001])
        body.add_freejoint()
        body.explicitinertial = True
        body.mass, body.ipos = props.mass, props.com
        body.fullinertia = props.inertia[[0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2]]
        for k, piece in enumerate(collision_pieces(defn)):
            spec.add_mesh(name=f"{name}_{k}", uservert=piece.vertices.ravel(), userface=piece.faces.ravel())
            body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"{name}_{k}", density=0)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, 500)
    for i, name in enumerate(NAMES):
        assert abs(data.xpos[i + 1][2]) < 1e-3, name
        assert abs(data.xquat[i + 1][0]) > np.cos(np.radians(0.5)), name
