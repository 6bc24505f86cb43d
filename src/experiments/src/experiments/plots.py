"""The run's figures (matplotlib, Agg), as PNG: Figures 7.1, 7.3, 7.4, 7.5 and trajectories.

Inputs: the TrialRows, and per trial the drilled surface (H, x0, y0, cell) and the trajectory
(t, tip (n, 3) in qr_cut [m], phase), as the runner stores them. Errors in mm; bars are the
mean, error bars one sample SD (as the thesis's Figure 7.3).
"""

import numpy as np

from experiments.configurations import CONFIGURATIONS, ORDER
from experiments.stats import summarise


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _by_config(rows, column):
    out = {}
    for name in ORDER:
        v = [getattr(r, column) for r in rows if r.configuration == name and r.status == "ok"]
        if v:
            out[name] = summarise(v)
    return out


def _bars(ax, stats, colour):
    names = list(stats)
    ax.bar(
        names,
        [stats[n].mean for n in names],
        yerr=[stats[n].sd for n in names],
        capsize=6,
        color=colour,
    )
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xticks(range(len(names)))
    ax.set_xticklabels([_tick(n) for n in names])


def _bar_size(stats):
    """Figure size (in) of a bar chart: 6 x 4, wider from five bars on (their labels)."""
    return (max(6.0, 1.5 * len(stats)), 4.0)


def _tick(name):
    thesis = CONFIGURATIONS[name].thesis_name
    return f"{name}\n(thesis {thesis})" if thesis else f"{name}\n(no thesis data)"


def position_error(path, rows):
    """Figure 7.3: global position error, mean with SD bars."""
    plt = _plt()
    stats = _by_config(rows, "error_global_mm")
    fig, ax = plt.subplots(figsize=_bar_size(stats))
    _bars(ax, stats, "tab:blue")
    ax.set(ylabel="global position error [mm]", title="Position error (Fig. 7.3), bars: SD")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def axis_errors(path, rows):
    """Figure 7.4: the error per axis, mean with SD bars."""
    plt = _plt()
    stats = [_by_config(rows, f"error_{a}_mm") for a in "xyz"]
    fig, ax = plt.subplots(figsize=(max(7.0, 1.5 * len(stats[0])), 4.0))
    names = list(stats[0])
    x = np.arange(len(names))
    for k, (a, s) in enumerate(zip("xyz", stats, strict=True)):
        ax.bar(
            x + (k - 1) * 0.25,
            [s[n].mean for n in names],
            0.25,
            yerr=[s[n].sd for n in names],
            capsize=4,
            label=a,
        )
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xticks(x)
    ax.set_xticklabels(names)
    ax.set(ylabel="error [mm] (qr_cut)", title="Error per axis (Fig. 7.4), bars: SD")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def diameter_error(path, rows):
    """Figure 7.5: diameter error against 5 mm, mean with SD bars."""
    plt = _plt()
    stats = _by_config(rows, "diameter_error_mm")
    fig, ax = plt.subplots(figsize=_bar_size(stats))
    _bars(ax, stats, "tab:orange")
    ax.set(ylabel="diameter error [mm]", title="Diameter error vs 5 mm (Fig. 7.5), bars: SD")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def holes(path, surfaces, target_xy, half=0.005):
    """Figure 7.1: one hole per configuration, top view of the depth. surfaces: {name:
    (H, x0, y0, cell)} in qr_cut [m]; the window is ``half`` [m] around the target."""
    plt = _plt()
    names = [n for n in ORDER if n in surfaces]
    fig, axes = plt.subplots(1, max(len(names), 1), figsize=(3.2 * max(len(names), 1), 3.4))
    axes = np.atleast_1d(axes)
    t = np.linspace(0, 2 * np.pi, 200)
    tx, ty = np.asarray(target_xy) * 1e3
    for ax, name in zip(axes, names, strict=False):
        H, x0, y0, h = surfaces[name]
        ny, nx = H.shape
        ext = np.array([x0 - h / 2, x0 + (nx - 0.5) * h, y0 - h / 2, y0 + (ny - 0.5) * h]) * 1e3
        ax.imshow(-H * 1e3, origin="lower", extent=ext, cmap="copper_r", vmin=0.0)
        ax.plot(tx + 2.5 * np.cos(t), ty + 2.5 * np.sin(t), "c--", lw=0.8)
        j, i = np.unravel_index(np.argmin(H), H.shape)  # the hole, wherever it went
        hx, hy = (x0 + i * h) * 1e3, (y0 + j * h) * 1e3
        cx, cy = (tx + hx) / 2, (ty + hy) / 2
        w = max(half * 1e3, 0.5 * max(abs(hx - tx), abs(hy - ty)) + 4.0)
        ax.set_xlim(cx - w, cx + w)
        ax.set_ylim(cy - w, cy + w)
        ax.set_title(_tick(name).replace("\n", " "), fontsize=9)
        ax.set_xlabel("x [mm]")
    axes[0].set_ylabel("y [mm] (qr_cut)")
    fig.suptitle("Drilled holes, top view (Fig. 7.1); dashed: the 5 mm target")
    fig.tight_layout(rect=(0, 0, 1, 0.92))
    fig.savefig(path, dpi=90)
    plt.close(fig)


def trajectories(path, tracks, target_xy, drill_phases=(3,)):
    """Tool-tip paths per configuration: top view and side view near the hole. tracks: {name:
    [(t, tip (n, 3), phase (n,))]} in qr_cut [m]; drilling samples (phase in drill_phases)
    drawn darker."""
    plt = _plt()
    names = [n for n in ORDER if n in tracks]
    fig, axes = plt.subplots(2, max(len(names), 1), figsize=(3.2 * max(len(names), 1), 6.4))
    axes = np.asarray(axes).reshape(2, -1)
    tx, ty = np.asarray(target_xy) * 1e3
    for k, name in enumerate(names):
        top, side = axes[0, k], axes[1, k]
        for _, tip, phase in tracks[name]:
            if len(tip) == 0:  # a trial that ended before the task (calibration refused)
                continue
            p = np.asarray(tip) * 1e3
            near = p[:, 2] < 5.0
            drilling = np.isin(phase, drill_phases)
            top.plot(p[near, 0], p[near, 1], lw=0.5, alpha=0.6)
            top.plot(p[drilling, 0], p[drilling, 1], "k", lw=0.6)
            side.plot(p[near, 0], p[near, 2], lw=0.5, alpha=0.6)
        top.plot(tx, ty, "r+", ms=10)
        top.set(title=name, xlabel="x [mm]", ylabel="y [mm]")
        top.set_aspect("equal")
        side.axhline(0.0, color="tan")
        side.set(xlabel="x [mm]", ylabel="z [mm]")
    fig.suptitle("Tool-tip paths below 5 mm over the block (qr_cut); black: drilling")
    fig.tight_layout(rect=(0, 0, 1, 0.92))
    fig.savefig(path, dpi=90)
    plt.close(fig)
