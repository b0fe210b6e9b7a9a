"""Plots of one mission directory: exploration.png, error.png and path.png.

Reads metrics.csv, trajectory.csv, top_view.csv and summary.json, as written
by `ipp mission run`. Usage: python3 plot_mission.py OUT_DIR
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {key: [float(r[key]) for r in rows] for key in (rows[0].keys() if rows else [])}


def read_top_view(path):
    with open(path) as f:
        header = dict(item.split("=") for item in f.readline().strip().split(","))
        grid = [[float(v) if v else math.nan for v in line.rstrip("\n").split(",")] for line in f]
    return {k: float(v) for k, v in header.items()}, grid


def title(summary):
    return "{} / {} / seed {}".format(
        os.path.basename(summary["mission"]), summary["planner"], summary["seed"])


def plot_exploration(out, metrics, summary):
    fig, ax = plt.subplots(figsize=(7, 4))
    minutes = [t / 60.0 for t in metrics["sim_time_s"]]
    ax.plot(minutes, [100 * r for r in metrics["explored_ratio"]], label="explored volume")
    ax.plot(minutes, [100 * r for r in metrics["surface_coverage"]], label="surface coverage")
    ax.set_xlabel("simulated time [min]")
    ax.set_ylabel("[%]")
    ax.set_ylim(0, 100)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right")
    ax.set_title(title(summary))
    fig.tight_layout()
    fig.savefig(os.path.join(out, "exploration.png"), dpi=120)
    plt.close(fig)


def plot_error(out, metrics, summary):
    fig, ax = plt.subplots(figsize=(7, 4))
    minutes = [t / 60.0 for t in metrics["sim_time_s"]]
    ax.plot(minutes, [100 * e for e in metrics["mean_error_m"]], label="mean |TSDF| error")
    ax.plot(minutes, [100 * e for e in metrics["rmse_m"]], label="RMSE")
    ax.set_xlabel("simulated time [min]")
    ax.set_ylabel("reconstruction error [cm]")
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right")
    ax.set_title(title(summary))
    fig.tight_layout()
    fig.savefig(os.path.join(out, "error.png"), dpi=120)
    plt.close(fig)


def plot_path(out, trajectory, summary):
    header, grid = read_top_view(os.path.join(out, "top_view.csv"))
    x0, y0, cell = header["min_x_m"], header["min_y_m"], header["cell_m"]
    extent = [x0, x0 + cell * header["columns"], y0, y0 + cell * header["rows"]]
    fig, ax = plt.subplots(figsize=(7, 7.4))
    image = ax.imshow(grid, origin="lower", extent=extent, cmap="Greys", interpolation="nearest")
    fig.colorbar(image, ax=ax, fraction=0.046, pad=0.02, label="world height [m]")
    x, y, t = trajectory["x_m"], trajectory["y_m"], trajectory["sim_time_s"]
    ax.plot(x, y, color="0.6", linewidth=0.5)
    path = ax.scatter(x, y, c=[v / 60.0 for v in t], s=2, cmap="viridis")
    fig.colorbar(path, ax=ax, orientation="horizontal", fraction=0.05, pad=0.1,
                 label="simulated time [min]")
    if x:
        ax.plot(x[0], y[0], "o", color="tab:blue", markersize=8, label="start")
    if summary.get("collided"):
        cx, cy, _ = summary["collision"]["position_m"]
        ax.plot(cx, cy, "x", color="tab:red", markersize=12, mew=3, label="collision")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    ax.legend(loc="upper right", fontsize="small")
    ax.set_title("{}: {:.0f} m flown".format(title(summary), summary["distance_m"]))
    fig.tight_layout()
    fig.savefig(os.path.join(out, "path.png"), dpi=120)
    plt.close(fig)


def main():
    out = sys.argv[1]
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    metrics = read_csv(os.path.join(out, "metrics.csv"))
    trajectory = read_csv(os.path.join(out, "trajectory.csv"))
    plot_exploration(out, metrics, summary)
    plot_error(out, metrics, summary)
    plot_path(out, trajectory, summary)


if __name__ == "__main__":
    main()
