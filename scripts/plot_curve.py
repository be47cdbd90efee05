#!/usr/bin/python3
"""Plot a staircase curve.csv: q/P and eps_v against eps_1, one PNG.

Usage: /usr/bin/python3 scripts/plot_curve.py OUT/curve.csv [-o curve.png]

Needs Debian's python3-matplotlib (the interpreter /usr/bin/python3). Rows of the stages
"loading" and "unloading" are drawn (all rows for other test kinds); unloading branches in
another colour. Compression positive, strains from the start of the test (docs/formats.md).
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def branches(rows):
    """Consecutive runs of rows with the same loading/unloading stage."""
    runs = []
    for row in rows:
        stage = row["stage"]
        if not runs or runs[-1][0] != stage:
            runs.append((stage, []))
        runs[-1][1].append(row)
    return runs


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("curve")
    parser.add_argument("-o", "--output", help="PNG path (default: next to the curve)")
    args = parser.parse_args()
    rows = read_rows(args.curve)
    if not rows:
        sys.exit(f"{args.curve}: no rows")
    test_rows = [r for r in rows if r["stage"] in ("loading", "unloading")] or rows
    output = args.output or os.path.join(os.path.dirname(os.path.abspath(args.curve)), "curve.png")

    fig, (ax_q, ax_v) = plt.subplots(2, 1, sharex=True, figsize=(6, 7))
    colours = {"loading": "tab:blue", "unloading": "tab:red"}
    labelled = set()
    for stage, run in branches(test_rows):
        eps_1 = [float(r["eps_1"]) for r in run]
        colour = colours.get(stage, "tab:gray")
        label = stage if stage not in labelled else None
        labelled.add(stage)
        ax_q.plot(eps_1, [float(r["q_over_p"]) for r in run], ".-", ms=2, lw=0.8, color=colour, label=label)
        ax_v.plot(eps_1, [float(r["eps_v"]) for r in run], ".-", ms=2, lw=0.8, color=colour)
    ax_q.set_ylabel("q / P")
    ax_v.set_ylabel("eps_v (contraction > 0)")
    ax_v.set_xlabel("eps_1 (axial shortening)")
    ax_q.legend(loc="lower right")
    for ax in (ax_q, ax_v):
        ax.grid(alpha=0.3)
    fig.suptitle(os.path.basename(os.path.dirname(os.path.abspath(args.curve))) + f" ({len(test_rows)} states)")
    fig.tight_layout()
    tmp = output + ".tmp.png"
    fig.savefig(tmp, dpi=120)
    os.replace(tmp, output)  # atomic: never a half-written PNG
    print(output)


if __name__ == "__main__":
    main()
