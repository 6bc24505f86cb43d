"""The drilled block's files: an STL of the scanned surface and the hole's images.

STL: the top surface around the hole as the Gocator 3200 gives it, a height map triangulated
(two triangles per cell, every ``step`` cells; frame qr_cut, millimetres as the scanner's
files), cropped to the hole plus ``margin``. Images (matplotlib, Agg): a top view of the depth
and a vertical section through the hole's centre along x, both in mm in the marker's frame, the
target hole drawn in.
"""

import struct

import numpy as np


def crop(block, margin=0.0015):
    """(H, x0, y0) of the cells within ``margin`` [m] of the cut region (or all of them)."""
    cut = block.H < 0.0
    if not cut.any():
        return block.H, block.x0, block.y0
    m = int(np.ceil(margin / block.cell))
    js, is_ = np.nonzero(cut)
    j0, j1 = max(js.min() - m, 0), min(js.max() + m + 1, block.H.shape[0])
    i0, i1 = max(is_.min() - m, 0), min(is_.max() + m + 1, block.H.shape[1])
    return block.H[j0:j1, i0:i1], block.x0 + i0 * block.cell, block.y0 + j0 * block.cell


def write_stl(path, block, step=2, margin=0.0015):
    """Binary STL (mm) of the cropped height map, every ``step`` cells. Returns the triangles."""
    H, x0, y0 = crop(block, margin)
    H = H[::step, ::step]
    h = block.cell * step
    ny, nx = H.shape
    X, Y = np.meshgrid(x0 + h * np.arange(nx), y0 + h * np.arange(ny))
    V = np.stack([X, Y, H], axis=-1) * 1000.0
    a, b, c, d = V[:-1, :-1], V[:-1, 1:], V[1:, 1:], V[1:, :-1]
    tris = np.concatenate(
        [np.stack([a, b, c], -2).reshape(-1, 3, 3), np.stack([a, c, d], -2).reshape(-1, 3, 3)]
    )
    n = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-30)
    record = np.zeros(len(tris), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    record["n"], record["v"] = n, tris
    with open(path, "wb") as f:
        f.write(b"drilled block height map, qr_cut frame, mm".ljust(80, b" "))
        f.write(struct.pack("<I", len(tris)))
        f.write(record.tobytes())
    return len(tris)


def read_stl_count(path):
    """Number of triangles in a binary STL (for checks)."""
    with open(path, "rb") as f:
        f.seek(80)
        return struct.unpack("<I", f.read(4))[0]


def hole_images(path, block, scan, target_xy, title=""):
    """One PNG: top view (depth map) and the section y = scan centre, in mm."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    H, x0, y0 = crop(block)
    ny, nx = H.shape
    h = block.cell
    extent = np.array([x0 - h / 2, x0 + (nx - 0.5) * h, y0 - h / 2, y0 + (ny - 0.5) * h]) * 1e3
    fig, (top, side) = plt.subplots(1, 2, figsize=(9, 4))
    im = top.imshow(-H * 1e3, origin="lower", extent=extent, cmap="viridis")
    fig.colorbar(im, ax=top, label="depth [mm]")
    t = np.linspace(0, 2 * np.pi, 200)
    tx, ty = np.asarray(target_xy) * 1e3
    rr = 2.5  # mm: the 5 mm target
    top.plot(tx + rr * np.cos(t), ty + rr * np.sin(t), "w--", lw=1, label="target 5 mm")
    c = scan.centre * 1e3
    top.plot(c[0], c[1], "r+", ms=10, label="measured centre")
    top.set(xlabel="x [mm] (qr_cut)", ylabel="y [mm]", title="top view")
    top.legend(loc="upper right", fontsize=7)
    j = int(np.clip(round((scan.centre[1] - y0) / h), 0, ny - 1))
    xs = (x0 + h * np.arange(nx)) * 1e3
    side.fill_between(xs, H[j] * 1e3, -scan.depth * 1e3 - 1.0, color="tan", step="mid")
    side.axvline(tx - rr, color="k", ls="--", lw=0.8)
    side.axvline(tx + rr, color="k", ls="--", lw=0.8)
    side.set(xlabel="x [mm]", ylabel="z [mm]", title=f"section y = {c[1]:.2f} mm")
    side.set_aspect("equal")
    fig.suptitle(title)
    fig.tight_layout(rect=(0, 0, 1, 0.92))
    fig.savefig(path, dpi=90)
    plt.close(fig)
