"""The BOP format's files: camera, models, and each scene's images and annotations.

The layout and fields of the BOP benchmark (bop.felk.cvut.cz, `bop_toolkit`'s
`docs/bop_datasets_format.md`): lengths in millimetres, rotations as row-major 3×3 lists,
depth as 16-bit PNGs whose values times `depth_scale` are millimetres (0: no reading),
masks as 8-bit PNGs (255 inside), one JSON per scene keyed by image id.
"""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import trimesh

from transgrasp_env.objects import ObjectDefinition, render_mesh

DEPTH_SCALE = 0.1  # mm per depth unit: 0.1 mm steps up to 6.55 m (the Kinect reads to 4 m)
SYMMETRY_AXIS = {"axis": [0, 0, 1], "offset": [0, 0, 0]}  # every object is a solid of revolution


def write_json(path: Path, content: object) -> None:
    """A JSON file, keys sorted, one line per top-level entry's content as BOP writes them."""
    path.write_text(json.dumps(content, indent=1, sort_keys=True) + "\n")


def model_mesh_mm(definition: ObjectDefinition) -> trimesh.Trimesh:
    """The object's render mesh in its own frame (bottom centre, z up), in millimetres."""
    mesh = render_mesh(definition)
    mesh.apply_scale(1000.0)
    return mesh


def model_info(mesh_mm: trimesh.Trimesh) -> dict:
    """models_info.json's entry: diameter (the largest distance between two vertices), the
    bounding box, and the continuous symmetry about the object's axis."""
    hull = mesh_mm.convex_hull.vertices
    gaps = np.linalg.norm(hull[:, None, :] - hull[None, :, :], axis=-1)
    low, high = mesh_mm.bounds
    return {"diameter": float(gaps.max()),
            "min_x": float(low[0]), "min_y": float(low[1]), "min_z": float(low[2]),
            "size_x": float(high[0] - low[0]), "size_y": float(high[1] - low[1]),
            "size_z": float(high[2] - low[2]),
            "symmetries_continuous": [SYMMETRY_AXIS]}


def write_models(directory: Path, definitions: dict[int, ObjectDefinition]) -> None:
    """models/obj_XXXXXX.ply (mm, with vertex normals) and models/models_info.json."""
    directory.mkdir(parents=True, exist_ok=True)
    info = {}
    for obj_id, definition in sorted(definitions.items()):
        mesh = model_mesh_mm(definition)
        (directory / f"obj_{obj_id:06d}.ply").write_bytes(
            trimesh.exchange.ply.export_ply(mesh, encoding="binary", vertex_normal=True))
        info[str(obj_id)] = model_info(mesh)
    write_json(directory / "models_info.json", info)


def camera_json(K: np.ndarray, width: int, height: int) -> dict:
    """camera.json: the intrinsics every image shares."""
    return {"cx": float(K[0, 2]), "cy": float(K[1, 2]), "fx": float(K[0, 0]),
            "fy": float(K[1, 1]), "width": int(width), "height": int(height),
            "depth_scale": DEPTH_SCALE}


def depth_png(depth_m: np.ndarray) -> np.ndarray:
    """uint16 depth in units of `DEPTH_SCALE` mm: 0 where there is no reading (NaN) or the
    depth does not fit."""
    units = np.nan_to_num(depth_m, nan=0.0) * (1000.0 / DEPTH_SCALE)
    return np.where((units > 0) & (units < 65535.5), np.rint(units), 0).astype(np.uint16)


def write_png(path: Path, image: np.ndarray) -> None:
    """A PNG (colour images given RGB); raises if OpenCV cannot write it."""
    if image.ndim == 3:
        image = cv2.cvtColor(image, cv2.COLOR_RGB2BGR)
    if not cv2.imwrite(str(path), image):
        raise OSError(f"could not write {path}")


def row_major(matrix: np.ndarray) -> list[float]:
    """A 3×3 matrix (a rotation, or K) as BOP lists it: 9 numbers, row by row."""
    return [float(v) for v in np.asarray(matrix).reshape(9)]


def translation_mm(translation_m: np.ndarray) -> list[float]:
    return [float(v) * 1000.0 for v in np.asarray(translation_m).reshape(3)]


README = """\
# A transparent-object RGB-D data set in the BOP format

Written by `transgrasp dataset` ({version}): {scenes} scenes x {views} views, {width}x{height},
from the PR2's head Kinect, simulated (MuJoCo, with the Kinect v1 depth model of
TransGrasp). The glass is seen as a Kinect sees it: mostly holes in `depth`.
`dataset.json` holds the seeds and every setting (the Kinect model's included);
the same command with the same settings writes the same files.

- `camera.json` - intrinsics (pixel centres at integer coordinates) and `depth_scale`.
- `models/obj_XXXXXX.ply` - each object's mesh in millimetres, in its own frame
  (origin at the bottom centre, z up its axis); `models_info.json` - diameter, bounding
  box and the continuous symmetry about z (every object is a solid of revolution).
  `dataset.json` names the object of each `obj_id`.
- `{split}/XXXXXX/` - one scene (its id is its seed); per image id:
  - `rgb/` - the Kinect's colour image (PNG);
  - `ir/` - the IR camera's image of the dot pattern (8-bit PNG; ray-traced sensor only);
  - `depth/` - the Kinect's depth (16-bit PNG; value x depth_scale = mm; 0 = no reading);
  - `depth_ideal/` - the depth of the first surface, glass included, as if it were opaque
    (for depth completion);
  - `mask/IMAGE_GT.png` - the whole silhouette of annotation GT, occlusion ignored;
  - `mask_visib/IMAGE_GT.png` - the part of it in view (not hidden by anything);
  - `scene_camera.json` - `cam_K`, `depth_scale`, `cam_R_w2c`, `cam_t_w2c` (mm);
    the world frame is the robot's start pose on the floor (x ahead, z up);
  - `scene_gt.json` - per annotation `obj_id`, `cam_R_m2c`, `cam_t_m2c` (mm);
  - `scene_gt_info.json` - `bbox_obj`, `bbox_visib` ([x, y, w, h]), `px_count_all`,
    `px_count_valid` (silhouette pixels with a depth reading: few, on glass),
    `px_count_visib`, `visib_fract`.

Every object whose silhouette reaches into an image is annotated in it.
"""


def read_image(scene: Path, im_id: int, camera: dict, scale: float
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Image `im_id` of a scene folder: colour (H, W, 3) uint8 RGB, depth float32 m (NaN = no
    reading; `scale` mm per unit) and K (3×3) from its `scene_camera.json` entry."""
    bgr = cv2.imread(str(scene / "rgb" / f"{im_id:06d}.png"), cv2.IMREAD_COLOR)
    raw = cv2.imread(str(scene / "depth" / f"{im_id:06d}.png"), cv2.IMREAD_UNCHANGED)
    if bgr is None or raw is None:
        raise ValueError(f"{scene}: image {im_id} cannot be read")
    depth = raw.astype(np.float32) * np.float32(scale / 1000.0)
    depth[raw == 0] = np.nan
    K = np.asarray(camera["cam_K"], float).reshape(3, 3)
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), depth, K
