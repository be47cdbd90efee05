"""The SEM path of a prepared 2D sample to q1, plotted with matplotlib (docs/python.md).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/sem_path.py [n] [seed]
writes sem_path.png: q/P against the axial strain eps_1 (compression positive) up to q1.
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import staircase

n = int(sys.argv[1]) if len(sys.argv) > 1 else 256
seed = int(sys.argv[2]) if len(sys.argv) > 2 else 1
# sem prepares the sample first (sample.from empty): frictionless compression to P, then mu = 0.25.
result = staircase.run({"sample": {"n": n, "seed": seed}, "test": {"kind": "sem"}},
                       progress=lambda line: print("\r" + line[:100], end="", file=sys.stderr))
print(file=sys.stderr)
curve, summary = result.curve, result.summary
loading = curve["stage"] == "loading"
plt.plot(curve["eps_1"][loading], curve["q_over_p"][loading], "-")
plt.xlabel("axial strain $\\varepsilon_1$")
plt.ylabel("$q / P$")
plt.title(f"SEM, {n} disks, seed {seed}: q1/P = {summary['q1_over_p']:.4f}")
plt.savefig("sem_path.png", dpi=120)
print(f"q1/P = {summary['q1_over_p']:.4f} after {summary['events']} events ({summary['sem_seconds']:.2f} s): sem_path.png")
