"""The scenario figure: load truth vs estimate with its band, grip force, slip margin, signals."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np

from .metrics import Summary


def scenario_figure(result: np.ndarray, summary: Summary, title: str, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = result["time"]
    fig, axes = plt.subplots(4, 1, figsize=(10, 11), sharex=True, constrained_layout=True)
    ax = axes[0]
    ax.fill_between(t, result["estimator.W_min"], result["estimator.W_max"], color="tab:blue", alpha=0.2,
                    label="estimated band [W_min, W_max]")
    ax.plot(t, result["estimator.W"], color="tab:blue", label="estimated W")
    ax.plot(t, result["load.W_true"], "k--", label="true load W_true")
    ax.set_ylabel("load [N]")
    ax.set_title(textwrap.fill(title, 110), fontsize=10)
    ax.legend(loc="upper left", fontsize=8)
    ax.text(0.99, 0.95, f"RMS error {summary.rms_error:.3g} N, band coverage {summary.band_coverage:.1%}",
            transform=ax.transAxes, ha="right", va="top", fontsize=8)

    ax = axes[1]
    ax.plot(t, result["estimator.F_g"], color="tab:green", label="squeeze F_g (jaw current)")
    ax.plot(t, result["plant.F_g_true"], "k--", label="true squeeze")
    ax.plot(t, result["estimator.F_g_required"], color="tab:red", label="required F_g (Eq. 18)")
    ax.set_ylabel("grip force [N]")
    ax.legend(loc="upper left", fontsize=8)

    ax = axes[2]
    ax.plot(t, np.minimum(result["estimator.slip_margin"], 10.0), color="tab:purple", label="slip margin mu F_g / W")
    ax.axhline(1.0, color="grey", lw=0.8)
    insecure = ~result["estimator.grip_secure"].astype(bool)
    ax.fill_between(t, 0, 10, where=insecure, color="tab:red", alpha=0.1, label="grip not secure")
    if "load.slipping" in result.dtype.names and result["load.slipping"].any():
        ax.fill_between(t, 0, 10, where=result["load.slipping"].astype(bool), color="k", alpha=0.1,
                        label="true slip")
    ax.set_ylim(0, 10)
    ax.set_ylabel("slip margin [1]")
    ax.legend(loc="upper left", fontsize=8)

    ax = axes[3]
    for i, color in zip((1, 2, 3), ("tab:blue", "tab:orange", "tab:green")):
        ax.plot(t, result[f"plant.I[{i}]"], color=color, label=f"I[{i}] [A]")
        ax.plot(t, result[f"estimator.tau[{i}]"] / 10.0, color=color, ls=":", label=f"tau[{i}] / 10 [N.m]")
    ax.plot(t, result["plant.I_jaw"], color="k", label="I_jaw [A]")
    ax.set_ylabel("currents, torques")
    ax.set_xlabel("time [s]")
    ax.legend(loc="upper left", fontsize=7, ncol=4)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
