"""q1 of the SEM path over a few seeds: the sample-to-sample spread of the end of regime I.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/q1_over_seeds.py [n] [seeds]
"""
import statistics
import sys

import staircase

n = int(sys.argv[1]) if len(sys.argv) > 1 else 100
seeds = int(sys.argv[2]) if len(sys.argv) > 2 else 4
q1 = []
for seed in range(1, seeds + 1):
    summary = staircase.run({"sample": {"n": n, "seed": seed}, "test": {"kind": "sem"}}).summary
    q1.append(summary["q1_over_p"])
    print(f"seed {seed}: q1/P = {q1[-1]:.4f} ({summary['q1_reason'][:60]})")
print(f"{n} disks, {seeds} samples: mean q1/P = {statistics.mean(q1):.4f}, "
      f"standard deviation {statistics.stdev(q1) if len(q1) > 1 else 0.0:.4f}")
