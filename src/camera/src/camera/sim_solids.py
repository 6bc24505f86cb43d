"""The sim world's blocks as solids for the depth camera (additive to camera.sim_world).

Each block top of the scene (the planes named "<name>_block") becomes a box from that top down
to the ground; the work block gets the target hole of the block model (diameter, depth) at its
true place, T_CUT^WS in the true work-marker frame. Faces are in iiwa_link_0 [m]. Rendered from
the poses the world gives, so placement errors modelled in the world show in the depth image.
"""

import numpy as np

from camera.block_solid import Hole, box_faces
from camera.transforms import invert


def world_solids(world, model, cut_to_ws_mm):
    """Faces (list of block_solid.Face, world frame) of the world's blocks.

    world: camera.sim_world.SimWorld; model: camera.block_solid.BlockModel (hole size);
    cut_to_ws_mm (3,): the true hole in qr_cut [mm]."""
    faces = []
    hole_world = world.ws_center(cut_to_ws_mm)[:3, 3]
    for plane in world.scene.planes:
        if not plane.name.endswith("_block"):
            continue
        T = plane.T_world_plane
        w, h = plane.size
        height = T[2, 3] - world.scene.ground_z
        hole = None
        if plane.name == "work_block":
            c = (invert(T) @ np.append(hole_world, 1.0))[:2]
            hole = Hole(c, model.hole.diameter, model.hole.depth, model.hole.segments)
        for f in box_faces((-w / 2, w / 2), (-h / 2, h / 2), height, hole, plane.name):
            faces.append(f.transformed(T))
    return faces
