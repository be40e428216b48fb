"""The densities of free vibration and buckling and their second variations."""

import pytest
import sympy as sp

import meshsym as ms
from meshsym.expressions import x
from meshsym.symbolic.dynamics import (
    AXIAL,
    EIGENVALUE,
    RHOA,
    eigen_density,
    eigen_forms,
    second_datum,
)
from meshsym.symbolic.variational import PHI_I, PHI_J
from meshsym.symbolic.weakform import S, U


def test_the_mass_and_geometric_integrands_are_the_textbook_ones():
    _, mass = eigen_forms("beam", "vibration")
    _, geometric = eigen_forms("beam", "buckling")
    assert sp.expand(mass.integrand("u", "u") - RHOA * PHI_I[0] * PHI_J[0]) == 0
    assert sp.expand(geometric.integrand("u", "u") - AXIAL * PHI_I[1] * PHI_J[1]) == 0
    stiffness, _ = eigen_forms("bar", "vibration")
    assert sp.expand(stiffness.integrand("u", "u") - S * PHI_I[1] * PHI_J[1]) == 0
    assert mass.load == () and geometric.load == ()  # homogeneous: no right-hand side


def test_the_functional_is_strain_energy_minus_lambda_times_the_second_energy():
    assert (
        eigen_density("beam", "vibration") == S * U[2] ** 2 / 2 - EIGENVALUE * RHOA * U[0] ** 2 / 2
    )
    assert (
        eigen_density("beam", "buckling") == S * U[2] ** 2 / 2 - EIGENVALUE * AXIAL * U[1] ** 2 / 2
    )


def test_bad_kinds_and_problems_are_refused():
    with pytest.raises(ms.MeshsymError, match="kind must be one of vibration, buckling"):
        eigen_forms("beam", "flutter")
    with pytest.raises(ms.MeshsymError, match="a bar along its axis does not buckle"):
        eigen_forms("bar", "buckling")


def test_the_second_datum_defaults_to_one():
    scene = ms.load_scene("cantilever-uniform")
    assert second_datum(scene, "vibration") == 1 and second_datum(scene, "buckling") == 1
    assert second_datum(ms.load_scene("greenhill-column"), "buckling") == 1 - x


def test_timoshenko_eigen_density_is_the_solvers():
    """One density for the closed form and the numeric B (shear="full" fields w, theta)."""
    from meshsym.symbolic.dynamics import RHOI, timoshenko_second_form
    from meshsym.symbolic.timoshenko import timoshenko_energy
    from meshsym.symbolic.variational import field_symbols

    w, th = field_symbols("w"), field_symbols("theta")
    strain = timoshenko_energy("full").strain_energy
    vib = eigen_density("timoshenko", "vibration")
    assert sp.expand(vib - strain + EIGENVALUE * (RHOA * w[0] ** 2 + RHOI * th[0] ** 2) / 2) == 0
    buck = eigen_density("timoshenko", "buckling")
    assert sp.expand(buck - strain + EIGENVALUE * AXIAL * w[1] ** 2 / 2) == 0
    matching = timoshenko_second_form("matching", "buckling", rotary=False).density
    wb, v = field_symbols("wb"), field_symbols("v")
    tau = sp.Symbol("tau", positive=True)
    assert sp.expand(matching - AXIAL * (wb[1] + tau * v[1]) ** 2 / 2) == 0
