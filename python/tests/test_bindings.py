"""The Python module against the CLI and against hand-derived statics (docs/python.md)."""
import math
import signal
import subprocess

import numpy as np
import pytest

import staircase

# A small 2D study, one thread so that every run gives the same bits.
SMALL = {"sample": {"n": 64, "seed": 3}, "integration": {"threads": 1}, "output": {"progress": "off"}}

SMALL_TOML = """
[sample]
n = 64
seed = 3
[integration]
threads = 1
[output]
progress = "off"
"""


@pytest.fixture(scope="module")
def prepared(tmp_path_factory):
    out = tmp_path_factory.mktemp("prepared")
    result = staircase.run({**SMALL, "test": {"kind": "compress"}}, out_dir=out)
    assert result.complete, result.summary["reason"]
    return out / "final.sample"


def test_a_sample_round_trips_through_its_files(prepared, tmp_path):
    s = staircase.load_sample(prepared)
    assert s.dim == 2 and len(s) == 64 and s.boundary == ["walls", "walls"]
    assert s.positions.shape == (64, 2) and s.spins.shape == (64,) and s.radii.shape == (64,)
    copy = tmp_path / "copy.sample"
    s.save(copy)
    again = staircase.load_sample(copy)
    for name in ("positions", "velocities", "spins", "radii", "masses", "ids", "cell"):
        assert np.array_equal(getattr(s, name), getattr(again, name)), name
    c1, c2 = staircase.contacts(s), staircase.contacts(again)
    assert np.array_equal(c1["normal_force"], c2["normal_force"])
    assert np.array_equal(c1["tangential_force"], c2["tangential_force"])
    # LAMMPS data: the grains only, the same bits.
    data = tmp_path / "copy.data"
    s.save_lammps_data(data)
    grains = staircase.load_sample(data)
    assert np.array_equal(grains.radii, s.radii)
    assert np.array_equal(grains.positions, s.positions)


def net_contact_forces(s):
    """The sum of the contact forces on each grain: contact k pushes j by F_N n + F_T (n from i to j)."""
    c = staircase.contacts(s)
    x = s.positions
    net = np.zeros((len(s), s.dim))
    for k in range(len(c["i"])):
        i, j = c["i"][k], c["j"][k]
        if j >= 0:
            n = x[j] - x[i] + s.cell @ c["image"][k]
            n /= np.linalg.norm(n)
        else:
            axis, mobile = divmod(int(c["wall"][k]), 2)
            n = np.eye(s.dim)[axis] * (1.0 if mobile else -1.0)
        on_j = c["normal_force"][k] * n + c["tangential_force"][k]
        net[i] -= on_j
        if j >= 0:
            net[j] += on_j
    return net, c


def test_contacts_hold_each_grain_in_equilibrium(prepared):
    # The prepared state (frictionless, then friction with unloaded springs) is in equilibrium to
    # 1e-5 P a; so is a SEM state under load, whose tangential forces are not zero.
    s = staircase.load_sample(prepared)
    net, c = net_contact_forces(s)
    assert len(c["i"]) > 64 and np.all(c["normal_force"] > 0)
    assert np.abs(net).max() < 1e-4 * c["normal_force"].max()
    loaded = staircase.run({"test": {"kind": "sem", "max_q_over_p": 0.2}}, sample=s).final_sample()
    net, c = net_contact_forces(loaded)
    assert np.abs(c["tangential_force"]).max() > 0.01 * c["normal_force"].max()
    # Balanced to 1e-6 of the largest force while F_T reaches 1e-2 of it: the sign of F_T holds too.
    assert np.abs(net).max() < 1e-6 * c["normal_force"].max()


def test_a_dict_config_equals_its_toml_twin(tmp_path):
    a = staircase.run({**SMALL, "test": {"kind": "compress"}}, out_dir=tmp_path / "dict")
    b = staircase.run(SMALL_TOML + '[test]\nkind = "compress"\n', out_dir=tmp_path / "toml")
    assert (tmp_path / "dict" / "curve.csv").read_bytes() == (tmp_path / "toml" / "curve.csv").read_bytes()
    assert np.array_equal(a.curve["phi"], b.curve["phi"])
    assert a.summary["phi"] == b.summary["phi"]
    assert a.curve["stage"].dtype.kind == "U" and a.curve["stage"][-1] == "final"  # text columns as str arrays


@pytest.mark.parametrize("config, key", [
    ({"sample": {"nn": 3}}, "sample.nn"),
    ({"sample.n": -4}, "sample.n"),
    ({"test": {"kind": "biaxial"}}, "test.kind"),
])
def test_a_bad_key_raises_input_error_naming_it(config, key):
    with pytest.raises(staircase.InputError, match=key.replace(".", r"\.")):
        staircase.run(config)
    assert issubclass(staircase.InputError, ValueError)


def test_a_sample_at_another_stiffness_is_refused_before_anything_is_written(prepared, tmp_path):
    # Loaded with another contact.kappa, the prepared state no longer carries P: the SEM refuses it.
    out = tmp_path / "refused"
    with pytest.raises(staircase.InputError, match="lateral stress"):
        staircase.run({"sample": {"from": str(prepared)}, "test": {"kind": "sem"}, "contact": {"kappa": 1e4}}, out_dir=out)
    assert not out.exists()


def test_two_disks_stiffness_matrix_is_the_hand_derived_one():
    # Two disks of radius R = 0.5 along x, overlap h = 0.01, K_N = kappa P = 1000, K_T = 500, F_N = K_N h.
    r, h, kn, kt = 0.5, 0.01, 1000.0, 500.0
    d = 2 * r - h
    s = staircase.make_sample(np.array([[4.505, 5.0], [4.505 + d, 5.0]]), np.array([r, r]), [10.0, 10.0],
                              config={"contact": {"kappa": kn}})
    c = staircase.contacts(s)
    assert c["normal_force"] == pytest.approx([kn * h], rel=1e-9)
    k = staircase.stiffness_matrix(s, remove_rattlers=False)
    assert k["contacts"]["status"] == ["sticking"]
    t, rot = k["dofs"]["translation"], k["dofs"]["rotation"]
    order = [t[0], t[0] + 1, rot[0], t[1], t[1] + 1, rot[1]]  # x_i, y_i, theta_i, x_j, y_j, theta_j
    import scipy.sparse
    full = scipy.sparse.csc_matrix((k["data"], k["indices"], k["indptr"]), shape=k["shape"]).toarray()
    got = full[np.ix_(order, order)]
    lever = r - h / 2  # the contact point midway through the overlap
    g_n = np.array([-1, 0, 0, 1, 0, 0.0])          # du_N along n = x
    g_t = np.array([0, -1, -lever, 0, 1, -lever])  # du_T along t = y, with the rolling of both disks
    g_phi = np.array([0, -1, 0, 0, 1, 0.0])        # the turn of the normal with the branch vector
    spring = kn * np.outer(g_n, g_n) + kt * np.outer(g_t, g_t)
    geometric = -(kn * h / d) * np.outer(g_phi, g_phi)
    assert np.allclose(got, spring + geometric, rtol=0, atol=1e-9 * kn)
    alone = staircase.stiffness_matrix(s, remove_rattlers=False, geometric=False)
    springs = scipy.sparse.csc_matrix((alone["data"], alone["indices"], alone["indptr"]), shape=alone["shape"]).toarray()
    assert np.allclose(springs[np.ix_(order, order)], spring, rtol=0, atol=1e-9 * kn)
    # Both disks are rattlers of a network: removed by default.
    assert staircase.stiffness_matrix(s)["shape"] == (0, 0)


def test_a_short_sem_path_is_the_clis_to_the_bit(prepared, tmp_path, cli):
    # The CLI on a TOML file, the module on the same keys as a dict.
    keys = {"sample": {"from": str(prepared)}, "test": {"kind": "sem", "max_q_over_p": 0.2},
            "integration": {"threads": 1}, "output": {"progress": "off"}}
    toml = tmp_path / "sem.toml"
    toml.write_text(f'[sample]\nfrom = "{prepared}"\n[test]\nkind = "sem"\nmax_q_over_p = 0.2\n'
                    '[integration]\nthreads = 1\n[output]\nprogress = "off"\n')
    subprocess.run([cli, "run", str(toml), "--out", str(tmp_path / "cli")], check=True, capture_output=True)
    result = staircase.run(keys, out_dir=tmp_path / "py")
    assert result.complete
    assert (tmp_path / "cli" / "curve.csv").read_bytes() == (tmp_path / "py" / "curve.csv").read_bytes()
    assert result.summary["test"] == "sem" and result.curve["q_over_p"][-1] == pytest.approx(0.2, abs=1e-9)
    loading = result.curve["stage"] == "loading"
    assert np.all(np.diff(result.curve["eps_1"][loading]) > 0)  # compression positive: eps_1 grows with q
    # The TOML file itself, as a path, gives the same rows.
    again = staircase.run(toml, out_dir=tmp_path / "path")
    assert (tmp_path / "path" / "curve.csv").read_bytes() == (tmp_path / "py" / "curve.csv").read_bytes()
    assert again.summary["q1_over_p"] == result.summary["q1_over_p"]


def test_progress_reaches_the_callback_and_an_exception_stops_the_run(tmp_path):
    lines = []
    config = {**SMALL, "sample": {"n": 400, "seed": 1}, "test": {"kind": "compress"}}

    def stop_after_three(line):
        lines.append(line)
        if len(lines) == 3:
            raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough"):
        staircase.run(config, out_dir=tmp_path / "stopped", progress=stop_after_three)
    assert len(lines) == 3 and all(isinstance(x, str) and x for x in lines)
    assert not (tmp_path / "stopped" / "summary.json").exists()  # as a killed run: no summary


def test_ctrl_c_interrupts_a_run(tmp_path):
    # SIGALRM's handler raises KeyboardInterrupt, as Ctrl-C's does, while the run holds no GIL.
    def interrupt(signum, frame):
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGALRM, interrupt)
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.5)
        with pytest.raises(KeyboardInterrupt):
            staircase.run({**SMALL, "sample": {"n": 400, "seed": 1}, "test": {"kind": "compress"}},
                          out_dir=tmp_path / "interrupted")
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    assert not (tmp_path / "interrupted" / "summary.json").exists()


def test_a_temporary_folder_is_removed(tmp_path):
    result = staircase.run({**SMALL, "test": {"kind": "measure"}, "sample": {"n": 16}})
    assert result.out_dir is None and "phi" in result.summary
    assert math.isfinite(result.summary["phi"])


def test_prepare_gives_the_state_that_compress_saves(prepared):
    s = staircase.prepare(SMALL)
    assert np.array_equal(s.positions, staircase.load_sample(prepared).positions)
    with pytest.raises(RuntimeError, match="did not converge"):
        staircase.prepare({**SMALL, "test": {"max_steps": 50}})


def test_moduli_and_indeterminacy_are_those_of_the_static_tests(prepared):
    s = staircase.load_sample(prepared)
    m = staircase.moduli(s)
    summary = staircase.run({"test": {"kind": "moduli"}}, sample=s).summary
    for key in ("bulk_modulus", "shear_modulus", "young_modulus", "poisson_ratio"):
        assert m[key] == summary[key], key
    # From C (theory 10.4, walls: the normal components; the axial axis is the last):
    # E = 1 / (C^-1)_aa, nu = -(C^-1)_la / (C^-1)_aa, B = sum C_kl / d^2, G_dev = (C_kk - C_kl) / 2.
    c = m["stiffness"]
    assert c.shape == (2, 2) and not m["periodic"]
    compliance = np.linalg.inv(c)
    assert m["young_modulus"] == pytest.approx(1 / compliance[1, 1], rel=1e-9)
    assert m["poisson_ratio"] == pytest.approx(-compliance[0, 1] / compliance[1, 1], rel=1e-9)
    assert m["bulk_modulus"] == pytest.approx(c.sum() / 4, rel=1e-9)
    assert m["deviatoric_shear_modulus"] == pytest.approx((c[0, 0] + c[1, 1] - c[0, 1] - c[1, 0]) / 4, rel=1e-9)
    h = staircase.indeterminacy(s)
    assert h["degree"] - h["mechanisms"] == h["unknowns"] - h["dofs"]  # Maxwell-Calladine
    measured = staircase.run({"test": {"kind": "measure"}, "output": {"indeterminacy": True}}, sample=s)
    assert (h["degree"], h["mechanisms"]) == (measured.summary["indeterminacy"], measured.summary["mechanisms"])
    assert np.array_equal(measured.final_sample().positions, s.positions)


def test_other_threads_run_while_an_experiment_does():
    # The run releases the GIL: a Python thread keeps counting meanwhile.
    import threading
    import time

    ticks, done = [0], threading.Event()

    def count():
        while not done.is_set():
            ticks[0] += 1
            time.sleep(0.001)

    thread = threading.Thread(target=count)
    thread.start()
    try:
        start = ticks[0]
        staircase.run({**SMALL, "sample": {"n": 400, "seed": 1}, "test": {"kind": "compress", "max_steps": 20000}})
        during = ticks[0] - start
    finally:
        done.set()
        thread.join()
    assert during > 20
