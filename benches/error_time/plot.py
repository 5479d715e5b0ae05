#!/usr/bin/env python3
"""Log-log plots of error against time from `lustre bench` CSV files.

    python3 benches/error_time/plot.py [benches/error_time/out/errors.csv] [-o docs/images/error_time.png]

One panel per (scene, study): RMSE against render seconds, one line per variant, each point a
sample count of the ladder (labelled at its ends). Needs matplotlib (`pip install matplotlib`).
"""
import argparse, csv, collections, os

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("csv", nargs="?", default="benches/error_time/out/errors.csv")
    ap.add_argument("-o", "--output", default="docs/images/error_time.png")
    ap.add_argument("--time", choices=["cpu", "wall"], default="cpu",
                    help="x axis: CPU seconds of the render (all threads; stable on a shared machine) or wall seconds")
    a = ap.parse_args()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = list(csv.DictReader(open(a.csv)))
    panels = collections.OrderedDict()
    for r in rows:
        key = (os.path.basename(r["scene"]).removesuffix(".lua"), r["study"])
        panels.setdefault(key, collections.OrderedDict()).setdefault(r["variant"], []).append(r)
    n = len(panels)
    cols = 3
    nrows = (n + cols - 1) // cols
    fig, axes = plt.subplots(nrows, cols, figsize=(5 * cols, 3.8 * nrows), squeeze=False)
    for ax, ((scene, study), variants) in zip(axes.flat, panels.items()):
        for name, pts in variants.items():
            pts.sort(key=lambda r: int(r["spp"]))
            col = "cpu_seconds" if a.time == "cpu" else "render_seconds"
            t = [float(r[col]) for r in pts]
            e = [float(r["rmse"]) for r in pts]
            ax.loglog(t, e, marker="o", ms=3, label=name)
            ax.annotate(f'{pts[0]["spp"]}', (t[0], e[0]), fontsize=7, xytext=(2, 2), textcoords="offset points")
            ax.annotate(f'{pts[-1]["spp"]} spp', (t[-1], e[-1]), fontsize=7, xytext=(2, 2), textcoords="offset points")
        ax.set_title(f"{scene}: {study}", fontsize=10)
        ax.set_xlabel("render CPU time (s)" if a.time == "cpu" else "render wall time (s)")
        ax.set_ylabel("RMSE vs reference")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.tight_layout()
    os.makedirs(os.path.dirname(a.output) or ".", exist_ok=True)
    fig.savefig(a.output, dpi=110)
    print(f"wrote {a.output}")

if __name__ == "__main__":
    main()
