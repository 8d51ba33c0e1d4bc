#!/usr/bin/env python3
"""Plots of a thirdeye report directory (called by `thirdeye report`).

Reads DIR/frames.csv and DIR/table1.csv and writes into DIR/plots/:
  nt_<case>.png          N(t) over the frames, as the study's Fig. 4 (seven matchers per panel)
  mn_bar.png             m_N per case and matcher with 95 % bootstrap intervals
  validation_<case>.png  N(t) against the ground-truth error, one point per (frame, matcher)
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return float("nan")


def main(out_dir):
    frames = read_csv(os.path.join(out_dir, "frames.csv"))
    table = read_csv(os.path.join(out_dir, "table1.csv"))
    plots = os.path.join(out_dir, "plots")
    os.makedirs(plots, exist_ok=True)
    cases = list(dict.fromkeys(r["case"] for r in frames))
    matchers = list(dict.fromkeys(r["matcher"] for r in frames))
    cmap = plt.get_cmap("tab20")
    colour = {m: cmap(i % 20) for i, m in enumerate(matchers)}
    markers = "osD^v<>"

    for case in cases:
        rows = [r for r in frames if r["case"] == case]
        groups = [matchers[i:i + 7] for i in range(0, len(matchers), 7)]
        fig, axes = plt.subplots(1, len(groups), figsize=(6.5 * len(groups), 3.8), squeeze=False)
        for ax, group in zip(axes[0], groups):
            for k, m in enumerate(group):
                pts = sorted((int(r["frame_index"]), num(r["n_t"])) for r in rows if r["matcher"] == m)
                ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=markers[k % 7],
                        color=colour[m], label=m, linewidth=1.2, markersize=4)
            ax.set_xlabel("frame t")
            ax.set_ylabel("N(t), % accurately predicted")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8, ncol=2)
        fig.suptitle(f"{case}: prediction error over the frames")
        fig.tight_layout()
        fig.savefig(os.path.join(plots, f"nt_{case}.png"), dpi=110)
        plt.close(fig)

    fig, ax = plt.subplots(figsize=(max(8, 0.55 * len(matchers) * len(cases)), 4.2))
    width = 0.8 / max(1, len(cases))
    for c, case in enumerate(cases):
        rows = {r["matcher"]: r for r in table if r["case"] == case}
        xs, ys, lo, hi = [], [], [], []
        for i, m in enumerate(matchers):
            r = rows.get(m)
            if not r or r["m_N"] == "":
                continue
            y = num(r["m_N"])
            xs.append(i + (c - (len(cases) - 1) / 2) * width)
            ys.append(y)
            lower, upper = num(r["ci_lower"]), num(r["ci_upper"])
            lo.append(0 if lower != lower else y - lower)
            hi.append(0 if upper != upper else upper - y)
        ax.bar(xs, ys, width=width, yerr=[lo, hi], capsize=2, label=case)
    ax.set_xticks(range(len(matchers)))
    ax.set_xticklabels(matchers, rotation=45, ha="right")
    ax.set_ylabel("m_N (%)")
    ax.grid(axis="y", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(plots, "mn_bar.png"), dpi=110)
    plt.close(fig)

    for case in cases:
        rows = [r for r in frames if r["case"] == case and r["bad1_nonocc"] != "" and r["n_t"] != ""]
        if not rows:
            continue
        fig, ax = plt.subplots(figsize=(6, 4.5))
        for m in matchers:
            pts = [(num(r["bad1_nonocc"]), num(r["n_t"])) for r in rows if r["matcher"] == m]
            if pts:
                ax.scatter([p[0] for p in pts], [p[1] for p in pts], s=16, color=colour[m], label=m)
        ax.set_xlabel("ground truth: bad > 1 px, non-occluded (%)")
        ax.set_ylabel("N(t) (%)")
        ax.set_title(f"{case}: prediction error against ground truth")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=2)
        fig.tight_layout()
        fig.savefig(os.path.join(plots, f"validation_{case}.png"), dpi=110)
        plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_report.py REPORT_DIR")
    main(sys.argv[1])
