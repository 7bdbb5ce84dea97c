#!/usr/bin/python3
# plot.py — pareto.png from the bench's results.csv: frame time vs error per method, and error vs time accumulating.
#
# Usage: app/bench/plot.py results.csv pareto.png   (or --check: exit 0 if matplotlib is importable)
# Debian: apt install python3-matplotlib; run with /usr/bin/python3.
import csv
import math
import os
import sys

METHODS = ["paper", "stratified", "filtered", "prefiltered"]
COLORS = {"paper": "#d62728", "stratified": "#1f77b4", "filtered": "#2ca02c", "prefiltered": "#9467bd"}
CHECKPOINTS = [("psnr", None), ("psnr_1s", "frames_1s"), ("psnr_2s", "frames_2s"), ("psnr_4s", "frames_4s"),
               ("psnr_8s", "frames_8s")]


def load(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def fnum(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def main(argv):
    if len(argv) == 2 and argv[1] == "--check":
        import matplotlib  # noqa: F401
        return 0
    if len(argv) != 3:
        sys.stderr.write("usage: plot.py results.csv pareto.png\n")
        return 2
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = load(argv[1])
    if not rows:
        sys.stderr.write("plot.py: %s has no rows\n" % argv[1])
        return 1
    scene, env = rows[0]["scene"], rows[0]["env"]
    sizes = []
    for r in rows:
        s = (int(r["width"]), int(r["height"]))
        if s not in sizes:
            sizes.append(s)
    primary = max(sizes, key=lambda s: s[0] * s[1])
    secondary = [s for s in sizes if s != primary]
    sel = [r for r in rows if r["scene"] == scene and r["env"] == env]

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12.5, 5.2))
    for m in METHODS:
        for size, style in [(primary, "-")] + [(s, "--") for s in secondary[:1]]:
            pts = sorted(((fnum(r["median_ms"]), fnum(r["rmse"]), int(r["spp"])) for r in sel
                          if r["method"] == m and (int(r["width"]), int(r["height"])) == size), key=lambda p: p[2])
            if not pts:
                continue
            label = "%s %dx%d" % (m, size[0], size[1]) if style == "-" else "%s %dx%d" % (m, size[0], size[1])
            ax1.plot([p[0] for p in pts], [p[1] for p in pts], style, marker="o" if style == "-" else ".",
                     color=COLORS[m], label=label, alpha=1.0 if style == "-" else 0.5)
            if style == "-":
                for t, e, spp in pts:
                    ax1.annotate(str(spp), (t, e), textcoords="offset points", xytext=(4, 3), fontsize=7, color=COLORS[m])
    for fps, name in [(60, "60 fps"), (30, "30 fps")]:
        ax1.axvline(1000.0 / fps, color="gray", lw=0.8, ls=":")
        ax1.text(1000.0 / fps, 1.0, " " + name, transform=ax1.get_xaxis_transform(), fontsize=7, color="gray", va="top")
    ax1.set_xscale("log")
    ax1.set_yscale("log")
    ax1.set_xlabel("GPU frame time (ms, median), labels = samples per pixel")
    ax1.set_ylabel("RMSE of one frame (linear, model pixels)")
    ax1.set_title("frame time vs error: %s / %s" % (scene, env), fontsize=10)
    ax1.grid(True, which="both", alpha=0.25)
    ax1.legend(fontsize=7, ncol=2)

    # Accumulating after the camera stops: PSNR vs time = frames x frame time, per method its best spp at each time.
    for m in METHODS:
        cand = [r for r in sel if r["method"] == m and (int(r["width"]), int(r["height"])) == primary]
        if not cand:
            continue
        envelope = {}
        for r in cand:
            ms = fnum(r["median_ms"])
            xs, ys = [], []
            for p, fcol in CHECKPOINTS:
                n = 1 if fcol is None else int(r[fcol])
                if xs and n * ms <= xs[-1]:
                    continue
                xs.append(n * ms)
                ys.append(min(fnum(r[p]), 99.0))
            ax2.plot(xs, ys, "-", color=COLORS[m], lw=0.6, alpha=0.35)
            for x, y in zip(xs, ys):
                envelope[x] = max(envelope.get(x, -1e9), y)
        pts = sorted(envelope.items())
        best, ex, ey = -1e9, [], []
        for x, y in pts:
            best = max(best, y)
            ex.append(x)
            ey.append(best)
        ax2.plot(ex, ey, "-", marker=".", color=COLORS[m], lw=2, label=m)
    ax2.axhline(40, color="gray", lw=0.8, ls=":")
    ax2.axhline(45, color="gray", lw=0.8, ls=":")
    ax2.axvline(2000, color="gray", lw=0.8, ls=":")
    ax2.text(2000, 0.02, " 2 s", transform=ax2.get_xaxis_transform(), fontsize=7, color="gray")
    ax2.set_xscale("log")
    ax2.set_xlabel("time since the camera stopped (ms) = frames x frame time at %dx%d" % primary)
    ax2.set_ylabel("PSNR of the accumulated image (dB, tone-mapped)")
    ax2.set_title("accumulation: thin = one spp setting, thick = best so far", fontsize=10)
    ax2.grid(True, which="both", alpha=0.25)
    ax2.legend(fontsize=8)

    r0 = rows[0]
    fig.suptitle("diffenv bench (%s) on %s, %s threads" % (r0["mode"], r0["device"], r0["threads"]), fontsize=11)
    fig.tight_layout()
    out = argv[2]
    tmp = out + ".tmp.%d.png" % os.getpid()
    fig.savefig(tmp, dpi=90, format="png")
    os.replace(tmp, out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
