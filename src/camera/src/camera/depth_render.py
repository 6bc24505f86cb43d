"""Depth of solids seen by the simulated depth camera: z-buffer of planar faces (no ROS).

The inverse z-depth of a plane is affine in the pixel coordinates (camera.sim_render), so each
face costs a polygon fill of its footprint (cv2.fillConvexPoly, holes erased) and one
multiply-add over its bounding box; back faces are culled. Also returns the cosine of the angle
between each pixel's ray and the surface normal, which the noise model needs (grazing dropouts).
Frames: T_world_cam (4, 4, m) is the depth optical frame; faces in the world [m].
"""

import functools

import cv2
import numpy as np

from camera.sim_render import (
    ACUSENSE_DEPTH,
    ground_inverse_depth,
    inverse_depth_coefficients,
    inverse_to_depth,
)
from camera.transforms import invert


@functools.lru_cache(maxsize=4)
def unit_rays(intr):
    """Unit rays (H, W, 3) float32 through every pixel centre (read-only, cached)."""
    u = (np.arange(intr.width, dtype=np.float32) - np.float32(intr.cx)) / np.float32(intr.fx)
    v = (np.arange(intr.height, dtype=np.float32) - np.float32(intr.cy)) / np.float32(intr.fy)
    rays = np.empty((intr.height, intr.width, 3), np.float32)
    rays[..., 0], rays[..., 1], rays[..., 2] = u[None, :], v[:, None], 1.0
    rays /= np.linalg.norm(rays, axis=-1, keepdims=True)
    rays.setflags(write=False)
    return rays


def _fill(shape, poly_px, holes_px, origin):
    mask = np.zeros(shape, np.uint8)
    cv2.fillConvexPoly(mask, np.rint((poly_px - origin) * 16).astype(np.int32), 1, cv2.LINE_8, 4)
    for h in holes_px:
        cv2.fillConvexPoly(mask, np.rint((h - origin) * 16).astype(np.int32), 0, cv2.LINE_8, 4)
    return mask.view(bool)


def render_solid_depth(scene, faces, T_world_cam, intr=ACUSENSE_DEPTH, z_range=(0.2, 2.0)):
    """(depth, cos_incidence): z-depth (H, W) float32 [m] (NaN: no hit or outside z_range) of
    the ground and the faces, and |cos| of the incidence angle (H, W) float32 (0 where no hit)."""
    inv = ground_inverse_depth(scene, T_world_cam, intr)
    ids = np.where(inv > 0, 0, -1).astype(np.int16)
    T_cam_world = invert(T_world_cam)
    R, t = T_cam_world[:3, :3], T_cam_world[:3, 3]
    cam = T_world_cam[:3, 3]
    normals = [R[:, 2]]  # the ground's normal (world z) in the camera
    u = np.arange(intr.width, dtype=np.float32)
    v = np.arange(intr.height, dtype=np.float32)
    K = intr.K
    for face in faces:
        if face.normal @ (cam - face.polygon[0]) <= 0:
            continue  # back face
        pc = face.polygon @ R.T + t
        if pc[:, 2].min() < 1e-3:
            continue
        px = pc @ K.T
        px = px[:, :2] / px[:, 2:]
        x0, y0 = np.maximum(np.floor(px.min(axis=0)).astype(int), 0)
        x1, y1 = np.minimum(np.ceil(px.max(axis=0)).astype(int) + 1, [intr.width, intr.height])
        if x1 <= x0 or y1 <= y0:
            continue
        holes = []
        for h in face.holes:
            hc = h @ R.T + t
            hp = hc @ K.T
            holes.append(hp[:, :2] / hp[:, 2:])
        mask = _fill((y1 - y0, x1 - x0), px, holes, np.array([x0, y0]))
        n = R @ face.normal
        a, b, c = inverse_depth_coefficients(n, float(n @ pc[0]), intr)
        p = np.float32(a) * u[None, x0:x1] + (np.float32(b) * v[y0:y1] + np.float32(c))[:, None]
        roi = inv[y0:y1, x0:x1]
        closer = mask & (p > roi)
        roi[closer] = p[closer]
        ids[y0:y1, x0:x1][closer] = len(normals)
        normals.append(n)
    normals = np.asarray(normals, np.float32)
    hit = ids >= 0
    cos = np.zeros(ids.shape, np.float32)
    cos[hit] = np.abs(np.einsum("ij,ij->i", unit_rays(intr)[hit], normals[ids[hit]]))
    return inverse_to_depth(inv, z_range), cos
