"""Plots of one mission directory: exploration.png, error.png and path.png.

Reads metrics.csv, trajectory.csv, tree.csv, top_view.csv and summary.json, as written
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


def plot_over_time(out, name, metrics, summary, curves, ylabel, legend_loc, top=None):
    """One figure of `curves` ((column, scale, label), ...) against simulated minutes."""
    fig, ax = plt.subplots(figsize=(7, 4))
    minutes = [t / 60.0 for t in metrics["sim_time_s"]]
    for column, scale, label in curves:
        ax.plot(minutes, [scale * v for v in metrics[column]], label=label)
    ax.set_xlabel("simulated time [min]")
    ax.set_ylabel(ylabel)
    ax.set_ylim(0, top)
    ax.grid(True, alpha=0.3)
    ax.legend(loc=legend_loc)
    ax.set_title(title(summary))
    fig.tight_layout()
    save(fig, os.path.join(out, name))


def save(fig, path):
    """Writes the figure whole or not at all (an interrupted plot leaves no
    truncated PNG that passes for a result)."""
    part = path + ".part"
    try:
        fig.savefig(part, dpi=120, format="png")
        os.replace(part, path)
    finally:
        plt.close(fig)
        if os.path.exists(part):
            os.remove(part)


def final_tree(path):
    """Positions of the nodes of the last tick's tree, read row by row: the file
    holds every tick's tree, which a long mission's would not fit in memory."""
    last_time, x, y = None, [], []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            if row["sim_time_s"] != last_time:
                last_time, x, y = row["sim_time_s"], [], []
            x.append(float(row["x_m"]))
            y.append(float(row["y_m"]))
    return x, y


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
    tree_x, tree_y = final_tree(os.path.join(out, "tree.csv"))
    ax.scatter(tree_x, tree_y, s=4, marker="+", color="tab:orange", linewidths=0.6,
               label="final tree")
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
    save(fig, os.path.join(out, "path.png"))


def main():
    out = sys.argv[1]
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    metrics = read_csv(os.path.join(out, "metrics.csv"))
    trajectory = read_csv(os.path.join(out, "trajectory.csv"))
    plot_over_time(out, "exploration.png", metrics, summary,
                   (("explored_ratio", 100, "explored volume"),
                    ("surface_coverage", 100, "surface coverage")),
                   "[%]", "lower right", top=100)
    plot_over_time(out, "error.png", metrics, summary,
                   (("mean_error_m", 100, "mean |TSDF| error"), ("rmse_m", 100, "RMSE")),
                   "reconstruction error [cm]", "upper right")
    plot_path(out, trajectory, summary)


if __name__ == "__main__":
    main()
