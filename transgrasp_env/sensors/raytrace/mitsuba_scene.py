"""A MuJoCo scene as two Mitsuba scenes, one for the IR camera (materials at 830 nm) and one
for the colour camera, kept at the live poses of `MjData` by rewriting vertex buffers.

Every geom the cameras draw (groups 0-2, not fully transparent) becomes a triangle mesh
in its own frame: MuJoCo's meshes with their per-corner normals (smooth glass, sharp rims),
boxes, cylinders and spheres from trimesh, planes as rectangles. Materials come from the
optical class and the object files' `[optics]`: glass a smooth dielectric at its IOR (its
render mesh has the real inner and outer wall), absorbers and diffuse objects Lambertian
(at their IR albedo for the IR scene, their colour for the colour one), metal a rough
conductor. The robot and the table are Lambertian at their material colours.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from types import ModuleType

import mujoco
import numpy as np
import trimesh

from transgrasp_env.scene import Scene

ROBOT_ABSORBER_IR_ALBEDO = 0.03
_PLANE_HALF_SIZE = 15.0  # m: an infinite MuJoCo plane, drawn this far


@dataclass(frozen=True)
class GeomMesh:
    """One drawn geom as a triangle soup in its own frame."""

    geom: int
    vertices: np.ndarray  # (3F, 3) float32, three corners a face
    normals: np.ndarray | None  # (3F, 3) float32 per-corner normals, or None (flat)
    colour: tuple[float, float, float]
    optical_class: str
    ir_albedo: float
    ior: float
    roughness: float


def _primitive(model: mujoco.MjModel, geom: int) -> trimesh.Trimesh | None:
    kind, size = int(model.geom_type[geom]), model.geom_size[geom]
    types = mujoco.mjtGeom
    if kind == types.mjGEOM_BOX:
        return trimesh.creation.box(extents=2 * size)
    if kind == types.mjGEOM_CYLINDER:
        return trimesh.creation.cylinder(radius=size[0], height=2 * size[1], sections=48)
    if kind == types.mjGEOM_SPHERE:
        return trimesh.creation.icosphere(subdivisions=3, radius=size[0])
    if kind == types.mjGEOM_CAPSULE:
        return trimesh.creation.capsule(height=2 * size[1], radius=size[0], count=[24, 24])
    if kind == types.mjGEOM_ELLIPSOID:
        sphere = trimesh.creation.icosphere(subdivisions=3)
        sphere.apply_scale(size)
        return sphere
    if kind == types.mjGEOM_PLANE:
        half = [s if s > 0 else _PLANE_HALF_SIZE for s in size[:2]]
        half = [min(h, _PLANE_HALF_SIZE) for h in half]
        corners = np.array([[-half[0], -half[1], 0], [half[0], -half[1], 0],
                            [half[0], half[1], 0], [-half[0], half[1], 0]])
        return trimesh.Trimesh(corners, [[0, 1, 2], [0, 2, 3]], process=False)
    return None


def _colour(model: mujoco.MjModel, geom: int) -> tuple[float, float, float]:
    material = int(model.geom_matid[geom])
    if material < 0:
        return tuple(float(c) for c in model.geom_rgba[geom][:3])
    rgb = model.mat_rgba[material][:3].astype(float)
    texture = int(model.mat_texid[material][mujoco.mjtTextureRole.mjTEXROLE_RGB])
    if texture >= 0:  # a texture's mean colour (the table's grain is left out)
        start = model.tex_adr[texture]
        size = model.tex_width[texture] * model.tex_height[texture] * model.tex_nchannel[texture]
        texels = model.tex_data[start:start + size].reshape(-1, model.tex_nchannel[texture])
        rgb = rgb * texels[:, :3].mean(axis=0) / 255.0
    return tuple(float(c) for c in rgb)


def geom_meshes(scene: Scene) -> list[GeomMesh]:
    """Every geom the cameras draw, as `GeomMesh`es."""
    model = scene.model
    meshes = []
    for geom in range(model.ngeom):
        if model.geom_group[geom] > 2 or model.geom_rgba[geom][3] == 0:
            continue
        if int(model.geom_type[geom]) == mujoco.mjtGeom.mjGEOM_MESH:
            mesh = int(model.geom_dataid[geom])
            faces = model.mesh_face[model.mesh_faceadr[mesh]:
                                    model.mesh_faceadr[mesh] + model.mesh_facenum[mesh]]
            vertices = model.mesh_vert[model.mesh_vertadr[mesh] + faces.ravel()]
            normal_ids = model.mesh_facenormal[model.mesh_faceadr[mesh]:
                                               model.mesh_faceadr[mesh] + model.mesh_facenum[mesh]]
            normals = model.mesh_normal[model.mesh_normaladr[mesh] + normal_ids.ravel()]
        else:
            primitive = _primitive(model, geom)
            if primitive is None:
                continue
            vertices, normals = primitive.vertices[primitive.faces.ravel()], None
        owner = int(scene.geom_object[geom])
        optical = scene.geom_optical_class[geom]
        colour = _colour(model, geom)
        if owner >= 0:
            definition = scene.objects[owner].definition
            ir_albedo = definition.infrared_albedo
            ior, roughness = definition.ior, definition.roughness
            colour = tuple(float(c) for c in definition.rgba[:3])
        else:
            ir_albedo = ROBOT_ABSORBER_IR_ALBEDO if optical == "absorber" else float(np.mean(colour))
            ior, roughness = 1.5, 0.15
        meshes.append(GeomMesh(geom, np.ascontiguousarray(vertices, np.float32),
                               None if normals is None else np.ascontiguousarray(normals, np.float32),
                               colour, optical, ir_albedo, ior, roughness))
    return meshes


def _bsdf(mesh: GeomMesh, infrared: bool) -> dict:
    if mesh.optical_class == "glass":
        return {"type": "dielectric", "int_ior": mesh.ior, "ext_ior": 1.000277}
    if mesh.optical_class == "specular":
        tint = (1.0, 1.0, 1.0) if infrared else mesh.colour
        return {"type": "roughconductor", "material": "Cr", "distribution": "ggx",
                "alpha": max(mesh.roughness, 1e-3),
                "specular_reflectance": {"type": "rgb", "value": list(tint)}}
    value = [mesh.ir_albedo] * 3 if infrared else list(mesh.colour)
    return {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": value}}}


class MitsubaScene:
    """The Mitsuba scene of one MuJoCo scene and material set; `update(data)` moves it."""

    def __init__(self, mi: ModuleType, scene: Scene, infrared: bool,
                 extra: dict | None = None) -> None:
        self._mi = mi
        self.meshes = geom_meshes(scene)
        entries: dict = {"type": "scene"}
        self._shapes = []
        # one BSDF a material, shared by its geoms: Dr.Jit traces every BSDF instance into
        # each call that dispatches on them, so 62 geoms with 12 materials trace 12, not 62
        bsdfs: dict[str, object] = {}
        for mesh in self.meshes:
            props = mi.Properties()
            material = json.dumps(_bsdf(mesh, infrared), sort_keys=True)
            if material not in bsdfs:
                bsdfs[material] = mi.load_dict(_bsdf(mesh, infrared))
            props["bsdf"] = bsdfs[material]
            shape = mi.Mesh(f"geom{mesh.geom}", len(mesh.vertices), len(mesh.vertices) // 3, props,
                            has_vertex_normals=mesh.normals is not None)
            params = mi.traverse(shape)
            params["faces"] = mi.UInt(np.arange(len(mesh.vertices), dtype=np.uint32))
            params.update()
            entries[f"geom{mesh.geom}"] = shape
            self._shapes.append(shape)
        entries.update(extra or {})
        self.scene = mi.load_dict(entries)
        self.params = mi.traverse(self.scene)
        self._poses = np.full((len(self.meshes), 12), np.nan)

    def update(self, data: mujoco.MjData) -> None:
        """Moves every geom to its pose in `data` (only those that moved are rewritten)."""
        geoms = np.array([m.geom for m in self.meshes])
        poses = np.concatenate([data.geom_xpos[geoms], data.geom_xmat[geoms]], axis=1)
        moved = np.flatnonzero(~np.all(poses == self._poses, axis=1))
        for index in moved:
            mesh = self.meshes[index]
            rotation = data.geom_xmat[mesh.geom].reshape(3, 3).astype(np.float32)
            position = data.geom_xpos[mesh.geom].astype(np.float32)
            key = f"geom{mesh.geom}"
            self.params[f"{key}.vertex_positions"] = self._mi.Float(
                (mesh.vertices @ rotation.T + position).ravel())
            if mesh.normals is not None:
                self.params[f"{key}.vertex_normals"] = self._mi.Float(
                    (mesh.normals @ rotation.T).ravel())
        self._poses = poses
        if len(moved):
            self.params.update()
