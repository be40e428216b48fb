"""Free vibration by collocation: the pencil of the static rows and the inertia load.

RKPM collocation of the second-order equations converges at second order in
statics (notebook 06); its frequencies do the same. Dense and Arnoldi
eigenvalues of the same pencil agree to cond * eps."""

import numpy as np
import pytest

import meshsym as ms
from meshsym.numeric.collocation import SPHSettings, collocation_system, inertia_matrix
from meshsym.numeric.collocation_modes import solve_collocation_eigen


def test_inertia_rows_are_the_value_weights_times_rhoA():
    scene = ms.Scene.from_dict({"problem": "bar", "length": 1, "EA": 1, "rhoA": "1 + x",
                                "support": [{"x": 0, "type": "fixed"}]})  # fmt: skip
    system = collocation_system(scene, SPHSettings(nodes=11))
    B = inertia_matrix(system, lambda s: 1 + s).to_dense() * system.scale[:, None]
    seg = system.segments[0]
    dw = system.assembly.weights[0]
    # an interior row i: (1 + x_i) * D0_J(x_i); the condition rows (ends) have none
    for i in (3, 6):
        row = np.zeros(11)
        row[dw.first[i] : dw.first[i] + dw.width] = (1 + seg.nodes[i]) * dw.values[0][i]
        np.testing.assert_allclose(B[i], row, rtol=1e-14, atol=1e-15)
    assert not B[0].any() and not B[-1].any()


@pytest.mark.parametrize("name", ["simply-supported-vibration", "cantilever-vibration"])
def test_rkpm_frequencies_converge_at_second_order(name):
    """The mixed beam, 41 to 161 nodes. (The bar's errors change sign near 41 nodes
    and approach order 2 only slowly: benchmarks/modes_convergence.py shows it.)"""
    ns = (41, 81, 161)
    errs = np.array([ms.modes(name, count=3, method="sph", nodes=n).errors for n in ns])
    for j in range(3):
        slope = np.polyfit(np.log(1 / (np.array(ns) - 1)), np.log(errs[:, j]), 1)[0]
        assert 1.8 < slope < 2.3


def test_dense_and_arnoldi_agree():
    scene = ms.load_scene("cantilever-vibration")
    dense = solve_collocation_eigen(scene, SPHSettings(nodes=61), 4, dense=True)
    arnoldi = solve_collocation_eigen(scene, SPHSettings(nodes=61), 4, dense=False)
    cond = arnoldi.diagnostics["condition_estimate"]
    np.testing.assert_allclose(arnoldi.values, dense.values, rtol=100 * cond * 2.2e-16)
    xs = np.linspace(0, 1, 9)
    a, b = dense.shapes(xs, 0), arnoldi.shapes(xs, 0)
    np.testing.assert_allclose(a / a[-1], b / b[-1], rtol=0, atol=1e-7)


def test_the_whole_spectrum_counts_its_complex_eigenvalues():
    res = solve_collocation_eigen(ms.load_scene("simply-supported-vibration"),
                                  SPHSettings(nodes=41), None)  # fmt: skip
    # mixed beam: 2 x 41 unknowns, finite eigenvalues only where B has rows
    assert 30 < len(res.values) < 41
    assert res.diagnostics["complex_eigenvalues"] >= 0
    assert np.all(np.diff(res.values) >= 0)


def test_timoshenko_collocation_has_rotary_inertia_and_locks_when_slender():
    """The strong form of a simply supported Timoshenko beam with the inertia of w and
    theta. Thick (kGA L^2/EI = 10, rhoI = 0.01): the frequencies of the 2 x 2 pencil of
    tests/numeric/test_efg_modes_timoshenko.py, converging (measured 5e-5 to 5e-6 from
    41 to 161 nodes, order about 1.7), and the thickness-shear mode omega^2 = kGA/rhoI
    (w = 0, theta uniform: the collocated rows hold it to round-off, 1e-13). Slender
    (kGA L^2/EI = 1e8): the collocated equal-order fields lock, the first frequency
    many times too high (measured 25x at 41 nodes, 5.7x at 161)."""
    from tests.numeric.test_efg_modes_timoshenko import _scene, simply_supported

    ns = (41, 81, 161)
    errs = []
    for n in ns:
        m = ms.modes(_scene(10, rhoI=0.01), count=4, method="sph", nodes=n)
        exact = simply_supported(10, 4, rhoi=0.01)
        errs.append(np.abs(m.frequencies / exact - 1))
        assert abs(m.frequencies[3] ** 2 / 1000 - 1) < 1e3 * 2.2e-16 * 161
        np.testing.assert_allclose(m.errors, errs[-1], rtol=1e-6)  # its own closed form agrees
    slope = np.polyfit(np.log(1 / (np.array(ns) - 1)), np.log([e[0] for e in errs]), 1)[0]
    assert 1.3 < slope < 2.3
    x = np.linspace(0, 1, 5)
    np.testing.assert_allclose(m.rotation(3, x) / m.rotation(3, x)[0], 1, atol=1e-6)
    slender = ms.modes(_scene(1e8), count=1, method="sph", nodes=41)
    assert slender.frequencies[0] > 10 * simply_supported(1e8, 1)[0]
