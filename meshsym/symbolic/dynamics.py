r"""Energies of free vibration and of buckling: the second matrix of an eigenproblem.

Free vibration. With :math:`w(x, t) = \phi(x)\cos\omega t`, Hamilton's
principle for the kinetic energy :math:`T = \tfrac12\int \rho A\,\dot w^2\,dx`
and the strain energy :math:`U = \tfrac12\int S\,(w^{(m)})^2\,dx` (m = 1 bar,
m = 2 beam; S = EA or EI) makes the amplitude :math:`\phi` a stationary point
of the Rayleigh functional

.. math::
    \Pi_\omega[\phi] = \tfrac12\int_0^L S\,(\phi^{(m)})^2\,dx
                       - \omega^2\,\tfrac12\int_0^L \rho A\,\phi^2\,dx,

whose Euler-Lagrange equation is :math:`(S\phi'')'' = \omega^2\rho A\,\phi`
(beam) or :math:`-(S\phi')' = \omega^2\rho A\,\phi` (bar) (Meirovitch,
*Fundamentals of Vibrations*, 2001, ch. 7).

Buckling. A beam under a compressive axial force :math:`\lambda N(x)`
(compression positive, N a reference distribution) loses stability at the
multipliers :math:`\lambda` where the second variation of the total potential

.. math::
    \Pi_\lambda[w] = \tfrac12\int_0^L EI\,w''^2\,dx - \lambda\,\tfrac12\int_0^L N\,w'^2\,dx

stops being positive: its stationary points are the buckling modes
(Timoshenko & Gere, *Theory of Elastic Stability*, 1961, sec. 2.1; the Euler
equation :math:`(EI w'')'' + \lambda (N w')' = 0`).

With Galerkin's :math:`\phi^h = \sum_I \phi_I \hat\phi_I` both become
:math:`K\hat\phi = \lambda B\hat\phi`: K the stiffness (second variation of
the strain energy, as for statics, :mod:`meshsym.symbolic.weakform`) and B
the second variation of the kinetic density :math:`\tfrac12\rho A\,u_0^2`
(the consistent mass matrix, :math:`\lambda = \omega^2`) or of the geometric
density :math:`\tfrac12 N u_1^2` (the geometric stiffness). The densities
are written here once; :func:`meshsym.symbolic.variational.energy_form` takes
their variations and the numeric core generates the integrands.

The Timoshenko beam (:mod:`meshsym.symbolic.timoshenko`) has two fields, w and
the rotation :math:`\theta` of the cross-sections, and its kinetic density
holds the rotary inertia too (Timoshenko 1921; Meirovitch 2001, sec. 7.14):

.. math::
    \tfrac12\rho A\,w^2 + \tfrac12\rho I\,\theta^2
    \quad\text{(vibration)},\qquad \tfrac12 N\,w'^2 \quad\text{(buckling)},

written in the variables of each shear method (w = w_b + tau v and
:math:`\theta = w_b'` for ``matching``) by :func:`timoshenko_second_form`.
"""

from __future__ import annotations

import sympy as sp

from meshsym.errors import MeshsymError
from meshsym.symbolic.timoshenko import timoshenko_energy
from meshsym.symbolic.variational import EnergyForm, energy_form, field_symbols
from meshsym.symbolic.weakform import U, energy_density, order_of

__all__ = [
    "AXIAL",
    "EIGENPROBLEMS",
    "EIGENVALUE",
    "RHOA",
    "RHOI",
    "rotary_datum",
    "eigen_density",
    "eigen_forms",
    "geometric_density",
    "kinetic_density",
    "second_datum",
    "second_density",
    "slope",
    "timoshenko_second_form",
    "second_derivative_order",
]

#: The two eigenproblems: free vibration (lambda = omega^2) and buckling (lambda a load multiplier).
EIGENPROBLEMS = ("vibration", "buckling")

RHOA = sp.Symbol("rhoA")  # mass per unit length
RHOI = sp.Symbol("rhoI")  # rotary inertia per unit length (Timoshenko beam)
AXIAL = sp.Symbol("N")  # reference axial force, compression positive
EIGENVALUE = sp.Symbol("lambda")  # omega^2 (vibration) or the load multiplier (buckling)


def kinetic_density() -> sp.Expr:
    r"""Kinetic energy density of the amplitude: :math:`\tfrac12\rho A\,u_0^2`."""
    return RHOA * U[0] ** 2 / 2


def geometric_density() -> sp.Expr:
    r"""Work density of the reference compression: :math:`\tfrac12 N\,u_1^2`."""
    return AXIAL * U[1] ** 2 / 2


def _check(problem: str, kind: str) -> None:
    if kind not in EIGENPROBLEMS:
        raise MeshsymError(f"kind must be one of {', '.join(EIGENPROBLEMS)}, got {kind!r}")
    order_of(problem)  # refuses anything but bar and beam
    if kind == "buckling" and problem != "beam":
        raise MeshsymError("a bar along its axis does not buckle: buckling is for problem = 'beam'")


def second_density(kind: str) -> sp.Expr:
    """The density whose second variation is B: kinetic (vibration) or geometric (buckling)."""
    return kinetic_density() if kind == "vibration" else geometric_density()


def second_derivative_order(kind: str) -> int:
    """Highest derivative in B's density: 0 (mass) or 1 (geometric stiffness)."""
    return 0 if kind == "vibration" else 1


def eigen_density(problem: str, kind: str) -> sp.Expr:
    r"""The density :math:`\tfrac12 S (u^{(m)})^2 - \lambda\,b(u)` of the module docstring.

    A Timoshenko beam's is in the fields w and theta (``shear="full"``), with
    the rotary inertia term: strain energy minus lambda times
    :func:`timoshenko_second_form`'s density.
    """
    if problem == "timoshenko":
        if kind not in EIGENPROBLEMS:
            raise MeshsymError(f"kind must be one of {', '.join(EIGENPROBLEMS)}, got {kind!r}")
        strain = timoshenko_energy("full").strain_energy
        return strain - EIGENVALUE * timoshenko_second_form("full", kind, rotary=True).density
    _check(problem, kind)
    return energy_density(problem) - EIGENVALUE * second_density(kind)


def eigen_forms(problem: str, kind: str) -> tuple[EnergyForm, EnergyForm]:
    """``(stiffness form, B form)`` over the one field ``u``: K and the mass or geometric matrix."""
    _check(problem, kind)
    stiffness = energy_form(("u",), energy_density(problem), "strain energy")
    name = "kinetic energy" if kind == "vibration" else "work of the axial force"
    return stiffness, energy_form(("u",), second_density(kind), name)


def second_datum(scene, kind: str) -> sp.Expr:
    """The scene's coefficient of B: ``rhoA`` (vibration) or ``axial_force``, default 1."""
    value = scene.rhoA if kind == "vibration" else scene.axial_force
    return sp.Integer(1) if value is None else value


def rotary_datum(scene) -> sp.Expr:
    """The scene's rotary inertia per length ``rhoI`` (Timoshenko beam), default 0."""
    return sp.Integer(0) if scene.rhoI is None else scene.rhoI


def slope(quantity: sp.Expr, fields) -> sp.Expr:
    """The x-derivative of a pointwise quantity in the fields' symbols (f_k -> f_(k+1))."""
    shift = {}
    for f in fields:
        syms = field_symbols(f)
        shift.update({syms[k]: syms[k + 1] for k in range(len(syms) - 1)})
    if any(field_symbols(f)[-1] in quantity.free_symbols for f in fields):
        raise MeshsymError(f"{quantity} holds a field's highest derivative: no slope of it here")
    return quantity.subs(shift, simultaneous=True)


def timoshenko_second_form(shear_method: str, kind: str, rotary: bool) -> EnergyForm:
    r"""B of the Timoshenko beam: the kinetic or geometric density of the module docstring.

    ``rotary``: whether the rotary inertia term :math:`\tfrac12\rho I\,\theta^2`
    is present (a scene with ``rhoI``).
    """
    if kind not in EIGENPROBLEMS:
        raise MeshsymError(f"kind must be one of {', '.join(EIGENPROBLEMS)}, got {kind!r}")
    form = timoshenko_energy(shear_method)
    w, theta = form.deflection, form.rotation
    if kind == "vibration":
        density = RHOA * w**2 / 2 + (RHOI * theta**2 / 2 if rotary else 0)
        return energy_form(form.fields, density, "kinetic energy")
    return energy_form(form.fields, AXIAL * slope(w, form.fields) ** 2 / 2,
                       "work of the axial force")  # fmt: skip
