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
def inverse_ray_norms(intr):
    """1 / |ray| (H, W) float32 of the z = 1 rays through every pixel centre (cached)."""
    u = (np.arange(intr.width, dtype=np.float32) - np.float32(intr.cx)) / np.float32(intr.fx)
    v = (np.arange(intr.height, dtype=np.float32) - np.float32(intr.cy)) / np.float32(intr.fy)
    inv = 1.0 / np.sqrt(u[None, :] ** 2 + v[:, None] ** 2 + 1.0)
    inv.setflags(write=False)
    return inv.astype(np.float32)


def _affine(coeffs, u, v):
    a, b, c = (np.float32(x) for x in coeffs)
    return a * u[None, :] + (b * v + c)[:, None]


def _ray_dot(n, intr):
    """(a, b, c) with n . ray(u, v) = a u + b v + c for the z = 1 ray of pixel (u, v)."""
    return (
        n[0] / intr.fx,
        n[1] / intr.fy,
        n[2] - n[0] * intr.cx / intr.fx - n[1] * intr.cy / intr.fy,
    )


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
    T_cam_world = invert(T_world_cam)
    R, t = T_cam_world[:3, :3], T_cam_world[:3, 3]
    cam = T_world_cam[:3, 3]
    u = np.arange(intr.width, dtype=np.float32)
    v = np.arange(intr.height, dtype=np.float32)
    inv_norm = inverse_ray_norms(intr)
    cos = np.abs(_affine(_ray_dot(R[:, 2], intr), u, v)) * inv_norm  # the ground's
    cos[inv <= 0] = 0.0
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
            hp = (h @ R.T + t) @ K.T
            holes.append(hp[:, :2] / hp[:, 2:])
        mask = _fill((y1 - y0, x1 - x0), px, holes, np.array([x0, y0]))
        n = R @ face.normal
        uu, vv = u[x0:x1], v[y0:y1]
        p = _affine(inverse_depth_coefficients(n, float(n @ pc[0]), intr), uu, vv)
        roi = inv[y0:y1, x0:x1]
        closer = mask & (p > roi)
        np.copyto(roi, p, where=closer)
        c = np.abs(_affine(_ray_dot(n, intr), uu, vv)) * inv_norm[y0:y1, x0:x1]
        np.copyto(cos[y0:y1, x0:x1], c, where=closer)
    return inverse_to_depth(inv, z_range), cos
