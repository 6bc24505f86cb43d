"""Simulated Acusense images: textured rectangles seen by a pinhole camera (no ROS).

Frames: T_world_cam (4, 4, m) is the optical frame (z forward, x right, y down) in the world;
a TexturedPlane's frame has the rectangle in its x-y plane, centred at the origin, x along the
texture's columns and y along its rows upwards (the ArUco marker convention, z out of the face).
Colour: each plane is warped into the view by its homography (cv2.warpPerspective, only over its
bounding box), drawn far to near; an infinite ground plane fills the rest. Depth: ray-plane
intersection per pixel. Images are (H, W, 3) uint8 RGB, depth (H, W) float32 in m (NaN = none).
"""

import functools
from dataclasses import dataclass

import cv2
import numpy as np

from camera.transforms import invert


class RenderError(ValueError):
    """Render parameters out of range."""


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics (plumb_bob, no distortion): size [px], focal lengths and centre [px]."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    @property
    def K(self):
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @classmethod
    def from_fov(cls, width, height, hfov_deg, vfov_deg=None):
        """Square pixels from the horizontal FOV unless vfov_deg is given; centre at the middle."""
        fx = (width / 2.0) / np.tan(np.radians(hfov_deg) / 2.0)
        fy = fx if vfov_deg is None else (height / 2.0) / np.tan(np.radians(vfov_deg) / 2.0)
        return cls(width, height, fx, fy, (width - 1) / 2.0, (height - 1) / 2.0)


# The Acusense at 1600x1200 (HFOV 42 deg) and its depth sensor at 640x400 (H49 x V29 deg).
ACUSENSE_RGB = Intrinsics(1600, 1200, 2084.0, 2084.0, 799.5, 599.5)
ACUSENSE_DEPTH = Intrinsics.from_fov(640, 400, 49.0, 29.0)


@dataclass
class TexturedPlane:
    """A rectangle of size (w, h) [m] at T_world_plane (4, 4, m) showing texture (h_px, w_px, 3)."""

    T_world_plane: np.ndarray
    size: tuple
    texture: np.ndarray
    name: str = ""
    layer: int = 0  # drawn by layer, then far to near: decals (markers) on layer 1


@dataclass
class Scene:
    """Planes above a ground plane z = ground_z [m] (world z up) of uniform ground_rgb."""

    planes: list
    ground_z: float = 0.0
    ground_rgb: tuple = (110, 110, 110)
    background_rgb: tuple = (20, 20, 20)


def _plane_homography(plane, T_cam_world, K):
    """Homography (3, 3) texture pixel -> image pixel, and the plane's corners in the camera."""
    tex_h, tex_w = plane.texture.shape[:2]
    w, h = plane.size
    A = np.array(
        [
            [w / tex_w, 0.0, -w / 2 + w / (2 * tex_w)],
            [0.0, -h / tex_h, h / 2 - h / (2 * tex_h)],
            [0, 0, 1],
        ]
    )
    T = T_cam_world @ plane.T_world_plane
    H = K @ np.column_stack([T[:3, 0], T[:3, 1], T[:3, 3]]) @ A
    corners = np.array([[-w / 2, -h / 2], [w / 2, -h / 2], [w / 2, h / 2], [-w / 2, h / 2]])
    corners_cam = corners @ T[:3, :2].T + T[:3, 3]
    return H, corners_cam


@functools.lru_cache(maxsize=4)
def _rays(intr):
    """Rays (H, W, 3) with z = 1 through every pixel centre (read-only, cached)."""
    u, v = np.meshgrid(np.arange(intr.width), np.arange(intr.height))
    rays = np.stack([(u - intr.cx) / intr.fx, (v - intr.cy) / intr.fy, np.ones(u.shape)], axis=-1)
    rays.setflags(write=False)
    return rays


def _ground_mask(scene, T_world_cam, intr):
    """(H, W) bool: pixels whose ray meets the ground plane in front of the camera."""
    n = T_world_cam[:3, :3].T @ np.array([0.0, 0.0, 1.0])
    c = scene.ground_z - T_world_cam[2, 3]
    du = (n[0] / intr.fx) * (np.arange(intr.width, dtype=np.float32) - intr.cx)
    dv = (n[1] / intr.fy) * (np.arange(intr.height, dtype=np.float32) - intr.cy) + n[2]
    return c * (dv[:, None] + du[None, :]) > 0


def _ground_depth(scene, T_world_cam, rays):
    """z-depth (H, W) of the ground plane, inf where the ray misses it."""
    n = T_world_cam[:3, :3].T @ np.array([0.0, 0.0, 1.0])  # world z in the camera
    c = scene.ground_z - T_world_cam[2, 3]  # signed height of the ground below the camera
    denom = rays @ n
    with np.errstate(divide="ignore", invalid="ignore"):
        t = c / denom
    return np.where(np.isfinite(t) & (t > 0), t, np.inf)


def render_rgb(scene, T_world_cam, intr=ACUSENSE_RGB, noise_std=0.0, blur_sigma=0.0, rng=None):
    """RGB image (H, W, 3) uint8 of the scene from T_world_cam; noise_std in grey levels,
    blur_sigma (Gaussian) in pixels."""
    if noise_std < 0 or blur_sigma < 0:
        raise RenderError(f"noise_std = {noise_std}, blur_sigma = {blur_sigma}: must be >= 0")
    T_cam_world = invert(T_world_cam)
    ground = _ground_mask(scene, T_world_cam, intr)
    img = np.where(
        ground[..., None],
        np.asarray(scene.ground_rgb, np.float32),
        np.asarray(scene.background_rgb, np.float32),
    ).astype(np.float32)
    K = intr.K
    order = sorted(
        scene.planes,
        key=lambda p: (p.layer, -np.linalg.norm((T_cam_world @ p.T_world_plane)[:3, 3])),
    )
    for plane in order:
        H, corners = _plane_homography(plane, T_cam_world, K)
        if corners[:, 2].min() < 1e-3:
            continue  # (part of) the plane is behind the camera
        px = corners @ K.T
        px = px[:, :2] / px[:, 2:]
        x0, y0 = np.maximum(np.floor(px.min(axis=0)).astype(int) - 2, 0)
        x1, y1 = np.minimum(np.ceil(px.max(axis=0)).astype(int) + 3, [intr.width, intr.height])
        if x1 <= x0 or y1 <= y0:
            continue
        shift = np.array([[1.0, 0, -x0], [0, 1.0, -y0], [0, 0, 1]])
        tex = np.dstack(
            [plane.texture.astype(np.float32), np.ones(plane.texture.shape[:2], np.float32)]
        )
        warped = cv2.warpPerspective(
            tex,
            shift @ H,
            (int(x1 - x0), int(y1 - y0)),
            flags=cv2.INTER_LINEAR,
            borderMode=cv2.BORDER_CONSTANT,
            borderValue=0,
        )
        alpha = warped[..., 3:]
        roi = img[y0:y1, x0:x1]
        roi += alpha * (warped[..., :3] - roi)
    if blur_sigma > 0:
        img = cv2.GaussianBlur(img, (0, 0), blur_sigma)
    if noise_std > 0:
        rng = rng if rng is not None else np.random.default_rng()
        img += np.float32(noise_std) * rng.standard_normal(img.shape, dtype=np.float32)
        np.clip(img, 0, 255, out=img)
    return cv2.convertScaleAbs(img)  # rounds and saturates to 0..255


def add_noise(image, noise_std, rng=None):
    """Copy of a uint8 image with Gaussian pixel noise (std in grey levels), saturated."""
    if noise_std <= 0:
        return image.copy()
    rng = rng if rng is not None else np.random.default_rng()
    noise = np.float32(noise_std) * rng.standard_normal(image.shape, dtype=np.float32)
    return cv2.convertScaleAbs(np.clip(image.astype(np.float32) + noise, 0, 255))


def render_depth(scene, T_world_cam, intr=ACUSENSE_DEPTH, z_range=(0.2, 2.0)):
    """z-depth (H, W) float32 [m] by ray-plane intersection; NaN outside z_range or no hit."""
    rays = _rays(intr)
    depth = _ground_depth(scene, T_world_cam, rays)
    T_cam_world = invert(T_world_cam)
    for plane in scene.planes:
        T = T_cam_world @ plane.T_world_plane
        n, o = T[:3, 2], T[:3, 3]
        denom = rays @ n
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (n @ o) / denom
        hit = rays * t[..., None] - o
        local = hit @ T[:3, :2]
        w, h = plane.size
        inside = (np.abs(local[..., 0]) <= w / 2) & (np.abs(local[..., 1]) <= h / 2) & (t > 0)
        depth = np.where(inside & (t < depth), t, depth)
    depth = np.where((depth >= z_range[0]) & (depth <= z_range[1]), depth, np.nan)
    return depth.astype(np.float32)


def depth_to_points(depth, intr):
    """Points (N, 3) [m] in the depth optical frame and their pixel index mask (H, W) bool."""
    valid = np.isfinite(depth)
    rays = _rays(intr)
    return rays[valid] * depth[valid][:, None], valid
