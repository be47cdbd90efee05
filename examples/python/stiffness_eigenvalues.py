"""The lowest eigenvalues of the stiffness matrix of a small prepared packing, with scipy.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/stiffness_eigenvalues.py [n]
K is that of the contact network (rattlers out), in units of the contact stiffness K_N: its
symmetric part is positive definite for a stable packing (theory 10.2), and the lowest eigenvalue
measures how close the network is to a mechanism.
"""
import sys
import tempfile

import numpy as np
import scipy.linalg
import scipy.sparse

import staircase

n = int(sys.argv[1]) if len(sys.argv) > 1 else 64
with tempfile.TemporaryDirectory() as out:
    prepared = staircase.run({"sample": {"n": n, "seed": 1}, "test": {"kind": "compress"}}, out_dir=out)
    sample = staircase.load_sample(out + "/final.sample")
k = staircase.stiffness_matrix(sample)
K = scipy.sparse.csc_matrix((k["data"], k["indices"], k["indptr"]), shape=k["shape"])
kn = prepared.summary["kappa"]  # K_N = kappa P, with P = sample.pressure = 1 (the default)
# Rotations scaled by the mean radius so that every DOF is a length (as the path's min_eigenvalue).
scale = np.ones(K.shape[0])
radius = sample.radii.mean()
for g, rot in enumerate(k["dofs"]["rotation"]):
    if rot >= 0:
        scale[rot] = 1.0 / radius
S = scipy.sparse.diags(scale)
symmetric = (S @ K @ S).toarray()
symmetric = 0.5 * (symmetric + symmetric.T) / kn
values = scipy.linalg.eigvalsh(symmetric)
print(f"{K.shape[0]} DOFs, {K.nnz} stored entries, {len(k['contacts']['i'])} contacts in the network")
print("lowest eigenvalues / K_N:", np.array2string(values[:6], precision=4))
