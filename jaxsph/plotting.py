"""Figures (matplotlib, Agg): pressure fields as in the paper's Figs. 2-4, p(depth) as Fig. 5."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _fluid(snap):
    f = np.asarray(snap["kind"]) == 0
    return {k: np.asarray(snap[k])[f] for k in ("x", "y", "p")}


def pressure_fields(snaps: dict, path, title="", vmax=None):
    """Side-by-side scatter plots of fluid pressure; snaps: {label: snapshot dict}. Saves PNG."""
    fig, axes = plt.subplots(1, len(snaps), figsize=(5.2 * len(snaps), 4.8), squeeze=False)
    vmax = vmax or max(float(np.max(_fluid(s)["p"])) for s in snaps.values())
    for ax, (label, snap) in zip(axes[0], snaps.items()):
        d = _fluid(snap)
        sc = ax.scatter(d["x"], d["y"], c=d["p"], s=2, cmap="jet", vmin=0, vmax=vmax)
        wall = np.asarray(snap["kind"]) != 0
        ax.scatter(np.asarray(snap["x"])[wall], np.asarray(snap["y"])[wall], s=1, c="0.6")
        ax.set(title=label, xlabel="x [cm]", ylabel="y [cm]", aspect="equal")
    fig.colorbar(sc, ax=axes[0].tolist(), label="p [g/(cm s^2)]")
    if title:
        fig.suptitle(title)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def pressure_profile(snaps: dict, path, exact, title="", x_band=None):
    """Pressure against y for each snapshot with the exact line; exact(y) -> p. Saves PNG.

    x_band: (x0, x1) restricts to a vertical strip (e.g. around a crest or a trough).
    """
    fig, ax = plt.subplots(figsize=(5.5, 5))
    ys = []
    for (label, snap), m in zip(snaps.items(), ("o", "s", "^", "v")):
        d = _fluid(snap)
        sel = np.ones_like(d["x"], bool) if x_band is None else (d["x"] >= x_band[0]) & (d["x"] <= x_band[1])
        ax.plot(d["p"][sel], d["y"][sel], m, ms=2.5, alpha=0.6, label=label)
        ys.append(d["y"][sel])
    y = np.linspace(min(map(np.min, ys)), max(map(np.max, ys)), 50)
    ax.plot(exact(y), y, "k-", lw=1.2, label="exact rho g (H - y)")
    ax.set(xlabel="p [g/(cm s^2)]", ylabel="y [cm]", title=title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def stability_map(results: list[dict], path, key="rsin", title=""):
    """results: [{'scheme', key, 'stable', 'l2'}]; marks stable (o) and failed (x) runs."""
    fig, ax = plt.subplots(figsize=(7, 3))
    schemes = sorted({r["scheme"] for r in results})
    for k, sch in enumerate(schemes):
        for r in (r for r in results if r["scheme"] == sch):
            ax.plot(r[key], k, "o" if r["stable"] else "x", color="tab:green" if r["stable"] else "tab:red", ms=9)
            if r.get("l2") is not None and np.isfinite(r["l2"]):
                ax.annotate(f"{100 * r['l2']:.2g}%", (r[key], k), textcoords="offset points", xytext=(0, 8),
                            ha="center", fontsize=7)
    ax.set(yticks=range(len(schemes)), yticklabels=schemes, xlabel=f"{key}", title=title, ylim=(-0.7, len(schemes) - 0.3))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
