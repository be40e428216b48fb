"""Characteristic equations of the Timoshenko beam, against references derived apart.

References, none of them the module's transfer matrices:

* the simply supported beam: w = W sin(n pi x/L), theta = Theta cos(n pi x/L)
  put into the energy (SymPy integrates it) make a 2x2 eigenproblem per n,
  exact because these pairs are the modes; both spectra, and n = 0 (w = 0,
  theta constant: the thickness-shear mode at omega^2 = kGA/rhoI);
* Engesser's critical loads P_E/(1 + P_E/kGA);
* Huang's (1961) frequency equation of the cantilever, in cosh, cos, sinh, sin;
* the Euler-Bernoulli closed forms of :mod:`meshsym.symbolic.characteristic`,
  with the shear correction predicted to first order from the Euler-Bernoulli
  mode (its shear energy, Engesser's argument);
* symmetry: two equal pinned spans = the modes of one span pinned-pinned
  (antisymmetric) and clamped-pinned (symmetric).

Roots are refined to 30 digits, so agreement is checked at 1e-25 where both
sides are mpmath numbers and at 1e-12 (the brief) or round-off where one side
passes through float64.
"""

import functools

import mpmath as mp
import numpy as np
import pytest
import sympy as sp

import meshsym as ms
from meshsym.normalise import normalising_factor
from meshsym.symbolic.characteristic import characteristic_equation
from meshsym.symbolic.characteristic_timoshenko import STATE, TimoshenkoCharacteristic

X = sp.Symbol("X", real=True)
LAM = sp.Symbol("lam")
XS = np.linspace(0.0, 1.0, 2001)  # the samples of meshsym.normalise


@functools.cache  # a scene is validated (and its closed form cached) once
def scene(*supports, problem="timoshenko", kGA=16, rhoI=None, L=1, EI=1, rhoA=1, **extra):
    data = {"problem": problem, "length": L, "EI": EI, "rhoA": rhoA, **extra,
            "support": [{"x": a, "type": t} for a, t in supports]}  # fmt: skip
    if problem == "timoshenko":
        data["kGA"] = kGA
    if rhoI is not None:
        data["rhoI"] = rhoI
    return ms.Scene.from_dict(data)


def mp_values(ce, count):
    """omega (vibration) or the multipliers, as 30-digit mpmath numbers."""
    lam = sp.lambdify(ce.parameter, ce.eigenvalue, "mpmath")
    with mp.workdps(30):
        out = [lam(r) for r in ce.roots(count)]
        return [mp.sqrt(v) for v in out] if ce.kind == "vibration" else out


# ---- 1. the simply supported beam, both spectra ------------------------------------
_P = (
    sp.Symbol("n", integer=True, positive=True),
    *sp.symbols("EI kGA rhoA rhoI N L", positive=True),
)


@functools.cache
def _hessian(kind):
    """The 2x2 Hessian in (W, Theta) of the energy of w = W sin(k x), theta = Theta cos(k x),
    k = n pi/L (n an integer symbol, so sin(2 n pi) = 0), integrated by SymPy."""
    W, T = sp.symbols("W Theta")
    n, EI, kGA, rhoA, rhoI, N, L = _P
    k = n * sp.pi / L
    w, th = W * sp.sin(k * X), T * sp.cos(k * X)
    energy = EI * th.diff(X) ** 2 / 2 + kGA * (w.diff(X) - th) ** 2 / 2
    second = rhoA * w**2 / 2 + rhoI * th**2 / 2 if kind == "vibration" else N * w.diff(X) ** 2 / 2
    return sp.hessian(energy - LAM * second, [W, T]).applyfunc(
        lambda e: sp.integrate(sp.expand(sp.expand_trig(e).rewrite(sp.cos)), (X, 0, L))
    )


@functools.cache
def _branches(kind, rotary):
    """lambda of the mode n >= 1: the roots of det H (a quadratic in lambda with rotary
    inertia, linear without), as mpmath functions of (n, EI, kGA, rhoA, rhoI, N, L)."""
    H = _hessian(kind) if rotary else _hessian(kind).subs(_P[4], 0)
    return [sp.lambdify(_P, r, "mpmath") for r in sp.solve(sp.factor(H.det()), LAM)]


def simply_supported(kind, count, EI, kGA, rhoA=1, rhoI=0, N=1, L=1, modes=False):
    """The first ``count`` values (both spectra, and n = 0: w = 0, theta constant, whose
    energy (kGA - lam rhoI) Theta^2 L/2 gives lam = kGA/rhoI), mpmath, 40 digits;
    ``modes``: pairs (value, n) instead."""
    with mp.workdps(40):
        data = [mp.mpf(v.p) / v.q for v in map(sp.Rational, (EI, kGA, rhoA, rhoI, N, L))]
        found = [(data[1] / data[3], 0)] if kind == "vibration" and rhoI else []
        found += [
            (r(m, *data), m) for r in _branches(kind, bool(rhoI)) for m in range(1, count + 1)
        ]
        found = sorted(found)[:count]
        if kind == "vibration":
            found = [(mp.sqrt(v), m) for v, m in found]
        return found if modes else [v for v, _ in found]


SIMPLY_SUPPORTED = {
    "slender": {"kGA": 400},
    "thick": {"kGA": 16},
    "thick, rotary inertia": {"kGA": 16, "rhoI": sp.Rational(1, 50)},
    "units": {"kGA": 40, "rhoI": sp.Rational(1, 10), "EI": 3, "rhoA": 2, "L": 2},
}


@pytest.mark.parametrize("case", list(SIMPLY_SUPPORTED))
def test_simply_supported_vibration_both_spectra(case):
    """Every root of the first 8, in order, whichever branch: to 1e-12 as floats (the
    brief), to 1e-25 as mpmath numbers (30-digit roots against a 45-digit reference)."""
    args = SIMPLY_SUPPORTED[case]
    L = args.get("L", 1)
    ce = characteristic_equation(scene((0, "pinned"), (L, "roller"), **args))
    want = simply_supported("vibration", 8, args.get("EI", 1), args["kGA"],
                            args.get("rhoA", 1), args.get("rhoI", 0), L=L)  # fmt: skip
    np.testing.assert_allclose(ce.values(8), [float(v) for v in want], rtol=1e-12, atol=0)
    for got, ref in zip(mp_values(ce, 8), want, strict=True):
        assert abs(got / ref - 1) < 1e-25
    assert ce.rigid == 0


def test_high_modes_where_the_solutions_grow_by_e_to_the_75():
    """24 roots of a slender beam (kGA = 1e8 EI/L^2): at the last, sqrt(z1) L = 75, so the
    plain determinant of the conditions cancels 33 digits (float64 alone would fail from
    the 12th root on, e^37 eps = 1). The orthonormalised float64 scan and the raised
    precision keep every root: 1e-12 against the closed form."""
    ce = characteristic_equation(scene((0, "pinned"), (1, "roller"), kGA=10**8))
    want = simply_supported("vibration", 24, 1, 10**8)
    np.testing.assert_allclose(ce.values(24), [float(v) for v in want], rtol=1e-12, atol=0)


def test_the_second_spectrum_is_there():
    """With rhoI = 1/50 the cutoff omega_c = sqrt(kGA/rhoI) = sqrt(800) is the 3rd value
    (the thickness-shear mode, w = 0), not skipped although the solutions' character
    changes there (sqrt(z1) passes through 0), and the rest lie above it."""
    ce = characteristic_equation(scene((0, "pinned"), (1, "roller"), rhoI=sp.Rational(1, 50)))
    values = ce.values(8)
    assert values[2] == pytest.approx(np.sqrt(800), rel=1e-15)
    assert (values[3:] > np.sqrt(800)).all()


def test_two_close_roots_of_the_two_spectra_are_both_found():
    """rhoI tuned so that the second spectrum's n = 1 root meets the first's n = 4, then
    moved by 1e-3: the two roots are 4.4e-4 apart (relative), closer than a scan step
    (1/32 of a unit of the phase, about 6e-3 relative here). Both are found, in order."""

    def branch(n, rI):
        k = n * mp.pi
        b, c = (k**2 + 16) + rI * 16 * k**2, 16 * k**4  # rI lam^2 - b lam + c = 0
        d = mp.sqrt(b * b - 4 * rI * c)
        return (b - d) / (2 * rI), (b + d) / (2 * rI)

    with mp.workdps(40):
        meet = mp.findroot(lambda r: branch(1, r)[1] - branch(4, r)[0], 0.9)
        rI = sp.Rational(mp.nstr(meet * (1 + mp.mpf("1e-3")), 30))
    ce = characteristic_equation(scene((0, "pinned"), (1, "roller"), rhoI=rI))
    want = [float(v) for v in simply_supported("vibration", 10, 1, 16, 1, rI)]
    assert min(np.diff(want) / want[:-1]) < 1e-3
    np.testing.assert_allclose(ce.values(10), want, rtol=1e-12, atol=0)


@pytest.mark.parametrize("kGA, count", [(16, 20), (400, 8)])
def test_simply_supported_buckling_is_engessers(kGA, count):
    """P_n = P_E,n / (1 + P_E,n/kGA), P_E,n = EI (n pi/L)^2: to 1e-25 (mpmath); with
    kGA = 16 up to n = 20, where P_n = 15.94 is within 0.4% of kGA/N and the loads crowd
    (they accumulate at kGA/N, which the scan in k never reaches)."""
    ce = characteristic_equation(scene((0, "pinned"), (1, "roller"), kGA=kGA), "buckling")
    with mp.workdps(40):
        engesser = [(n * mp.pi) ** 2 / (1 + (n * mp.pi) ** 2 / kGA) for n in range(1, count + 1)]
    for got, ref in zip(mp_values(ce, count), engesser, strict=True):
        assert abs(got / ref - 1) < 1e-25
    energy = simply_supported("buckling", 8, 1, kGA)
    np.testing.assert_allclose(ce.values(8), [float(v) for v in energy], rtol=1e-12, atol=0)
    assert (ce.values(count) < kGA).all()


# ---- 2. the Euler-Bernoulli limit ------------------------------------------------------
EPS = 1e-8  # EI / (kGA L^2)
_FIXES = {"clamped": "dr", "pinned": "d", "roller": "d", "guided": "r", "free": ""}


@functools.cache
def _eb_basis(kind):
    """The textbook fundamental system and its first three derivatives, numpy in (p, x)."""
    p = sp.Symbol("p")
    if kind == "vibration":
        basis = [sp.cosh(p * X), sp.sinh(p * X), sp.cos(p * X), sp.sin(p * X)]
    else:
        basis = [sp.Integer(1), X, sp.cos(p * X), sp.sin(p * X)]
    return sp.lambdify((p, X), [[b.diff(X, j) for b in basis] for j in range(4)], "numpy")


def euler_bernoulli_mode(kind, ends, p, L, xs):
    """Derivatives 0..3 of the Euler-Bernoulli mode at the root p (beta or k) at ``xs``: the
    textbook fundamental system combined by the end conditions (w or its force, w' or the
    moment), float64."""

    def table(x):  # [derivative j][basis function i] at the points x
        return np.array([[np.broadcast_to(np.asarray(v, float), np.shape(x)) for v in row]
                         for row in _eb_basis(kind)(p, x)])  # fmt: skip

    rows = []
    for end, x in zip(ends, (0.0, L), strict=True):
        d = table(x)
        for dof, kin in (("d", 0), ("r", 1)):
            if dof in _FIXES[end]:
                rows.append(d[kin])
            elif kin == 0:  # EI w''' + lambda N w' = 0 (buckling: lambda N / EI = k^2)
                rows.append(d[3] + (p**2 * d[1] if kind == "buckling" else 0))
            else:
                rows.append(d[2])
    c = np.linalg.svd(np.array(rows))[2][-1]
    return np.einsum("i,jin->jn", c, table(xs))


def first_order_shear(kind, ends, p, L):
    """delta = (EI/kGA) int w'''^2 / int w''^2 on the Euler-Bernoulli mode.

    The shear force Q = EI w''' strains the section by Q/kGA and stores
    1/2 int Q^2/kGA: relative to the bending energy 1/2 int EI w''^2 that is
    delta, and to first order lambda_T = lambda_EB (1 - delta) (Engesser's
    argument, exact to first order for either eigenproblem; for the simply
    supported beam delta = EI k^2/kGA and lambda_T/lambda_EB = 1/(1 + delta)).
    Gauss-Legendre, 64 points, float64: the mode (p L < 12) loses at most
    e^12 eps = 4e-11 to cosh - sinh, far below the relative delta ~ 1e-6
    that the check needs.
    """
    t, wt = np.polynomial.legendre.leggauss(64)
    xs, wt = L * (t + 1) / 2, wt * L / 2
    d = euler_bernoulli_mode(kind, ends, float(p), L, xs)
    return EPS * L**2 * (wt @ d[3] ** 2) / (wt @ d[2] ** 2)


def check_shear_correction(T, E, ends, count, L=1):
    """0 < 1 - lambda_T/lambda_EB (min-max: Euler-Bernoulli's pairs (w, w') are a subset
    of Timoshenko's (w, theta), with the same mass or geometric energy), and the
    difference is the first-order correction delta up to its second order, which is
    delta^2 for the simply supported beam (1/(1 + delta) = 1 - delta + delta^2): the
    bound 2 delta^2 (mpmath values, round-off 1e-30 against delta^2 >= 1e-15)."""
    lam_t = sp.lambdify(T.parameter, T.eigenvalue, "mpmath")
    lam_e = sp.lambdify(E.parameter, E.eigenvalue, "mpmath")
    with mp.workdps(30):
        for k, (rt, re) in enumerate(zip(T.roots(count), E.roots(count), strict=True)):
            rel = 1 - lam_t(rt) / lam_e(re)
            delta = first_order_shear(T.kind, ends, re, L)
            assert 0 < rel
            assert abs(rel - delta) < 2 * delta**2, (k, rel, delta)


ENDS = {"cantilever": ("clamped", "free"), "clamped-clamped": ("clamped", "clamped"),
        "clamped-pinned": ("clamped", "pinned")}  # fmt: skip


@pytest.mark.parametrize("kind", ["vibration", "buckling"])
@pytest.mark.parametrize("name", list(ENDS))
def test_the_euler_bernoulli_limit(name, kind):
    """kGA = 1e8 EI/L^2, rhoI = 0: Timoshenko tends to Euler-Bernoulli, and the gap is
    the predicted shear correction (about 1e-8 (beta L)^2 times a constant of order 1
    that depends on the mode: 0.27 to 1.5 seen here, hence a computed prediction)."""
    ends = ENDS[name]
    supports = [(x, t) for x, t in zip((0, 1), ends, strict=True) if t != "free"]
    T = characteristic_equation(scene(*supports, kGA=10**8), kind)
    E = characteristic_equation(scene(*supports, problem="beam"), kind)
    check_shear_correction(T, E, ends, 3)


# ---- 3. a thick cantilever: Huang's frequency equation ----------------------------------
def huang(b, r2, s2, lib=mp):
    """Huang (1961), clamped-free: b^2 = rhoA L^4 omega^2/EI, r^2 = I/(A L^2), s^2 =
    EI/(kGA L^2), below the cutoff b^2 r^2 s^2 < 1 (``lib``: mpmath, or numpy)."""
    q = lib.sqrt((r2 - s2) ** 2 + 4 / b**2)
    alpha, beta = lib.sqrt((q - (r2 + s2)) / 2), lib.sqrt((q + (r2 + s2)) / 2)
    return (2 + (b**2 * (r2 - s2) ** 2 + 2) * lib.cosh(b * alpha) * lib.cos(b * beta)
            - b * (r2 + s2) / lib.sqrt(1 - b**2 * r2 * s2)
            * lib.sinh(b * alpha) * lib.sin(b * beta))  # fmt: skip


@pytest.mark.parametrize("rhoI", [0, sp.Rational(1, 50)])
def test_thick_cantilever_against_huang(rhoI):
    """kGA L^2/EI = 16 (s^2 = 1/16): the fundamental frequency is below Euler-Bernoulli's
    (3.09 and 3.01 against 3.516), and every root of Huang's equation found by its own
    scan in b (below the cutoff, or b < 40) is one of ours, in order: 1e-13, the float64
    value of a 30-digit root against Huang's root refined at 30 digits."""
    ce = characteristic_equation(scene((0, "clamped"), rhoI=rhoI or None))
    eb = characteristic_equation(scene((0, "clamped"), problem="beam"))
    assert ce.values(1)[0] < 0.9 * eb.values(1)[0]
    r2, s2 = (mp.mpf(rhoI.p) / rhoI.q if rhoI else mp.mpf(0)), mp.mpf(1) / 16
    top = 40 if rhoI == 0 else float(1 / mp.sqrt(r2 * s2)) * (1 - 1e-9)
    with mp.workdps(30):
        grid = np.linspace(0.5, top, 4000)
        f = huang(grid, float(r2), float(s2), np)  # the scan in float64, roots at 30 digits
        at = np.flatnonzero(np.sign(f[:-1]) != np.sign(f[1:]))
        roots = [float(mp.findroot(lambda b: huang(b, r2, s2), (grid[i], grid[i + 1]),
                                   solver="illinois")) for i in at]  # fmt: skip
    assert len(roots) >= 3
    np.testing.assert_allclose(ce.values(len(roots)), roots, rtol=1e-13, atol=0)
    if rhoI:  # the next value is above the cutoff: Huang's equation does not cover it
        assert ce.values(len(roots) + 1)[-1] > top


# ---- 4. interior supports, free ends ----------------------------------------------------
def test_two_equal_spans_are_one_span_pinned_and_clamped():
    """Two equal pinned spans: antisymmetric modes are one span pinned-pinned, symmetric
    ones one span clamped-pinned (theta = 0 at the middle support), for any kGA, rhoI."""
    thick = {"kGA": 16, "rhoI": sp.Rational(1, 50)}
    two = characteristic_equation(scene((0, "pinned"), (1, "pinned"), (2, "roller"), L=2, **thick))
    pp = characteristic_equation(scene((0, "pinned"), (1, "roller"), **thick))
    cp = characteristic_equation(scene((0, "clamped"), (1, "roller"), **thick))
    want = np.sort(np.r_[pp.values(8), cp.values(8)])[:8]
    np.testing.assert_allclose(two.values(8), want, rtol=1e-13, atol=0)
    assert two.name == (
        "timoshenko pinned-roller, 1 interior support(s): free vibration, constant coefficients"
    )


def test_two_equal_spans_in_the_euler_bernoulli_limit():
    """kGA = 1e8 EI/l^2 (l = 1, the span): the two-span roots equal Euler-Bernoulli's
    two-span roots up to the shear correction predicted on the span's mode
    (pinned-pinned or clamped-pinned, by the symmetry of the previous test)."""
    T = characteristic_equation(scene((0, "pinned"), (1, "pinned"), (2, "roller"), L=2,
                                      kGA=10**8))  # fmt: skip
    E = characteristic_equation(scene((0, "pinned"), (1, "pinned"), (2, "roller"), L=2,
                                      problem="beam"))  # fmt: skip
    halves = []
    for ends in (("pinned", "pinned"), ("clamped", "pinned")):
        one = characteristic_equation(scene(*zip((0, 1), ends, strict=True), problem="beam"))
        halves += [(float(r), ends, r) for r in one.roots(4)]
    halves.sort(key=lambda h: h[0])
    lam_t = sp.lambdify(T.parameter, T.eigenvalue, "mpmath")
    lam_e = sp.lambdify(E.parameter, E.eigenvalue, "mpmath")
    with mp.workdps(30):
        for rt, re, (_, ends, r1) in zip(T.roots(4), E.roots(4), halves, strict=False):
            assert abs(re / r1 - 1) < 1e-25  # the Euler-Bernoulli symmetry, spans of length 1
            rel = 1 - lam_t(rt) / lam_e(re)
            delta = first_order_shear("vibration", ends, r1, 1)
            assert 0 < rel and abs(rel - delta) < 2 * delta**2


def test_free_free_rigid_modes_and_first_elastic_root():
    """Free-free: two rigid modes (lambda = 0, the null space at 0; never a root), and the
    elastic roots tend to Euler-Bernoulli's (cos cosh = 1) with the predicted shear gap."""
    T = characteristic_equation(scene(kGA=10**8))
    E = characteristic_equation(scene(problem="beam"))
    assert T.rigid == 2 == T.scene.rigid_motions
    assert T.values(1)[0] > 20  # 22.37: no zero root reported
    check_shear_correction(T, E, ("free", "free"), 2)


@pytest.mark.parametrize(
    "supports, rigid",
    [((), 2), (((0, "pinned"),), 1), (((0, "guided"), (1, "guided")), 1),
     (((0, "clamped"),), 0), (((0, "guided"), (1, "pinned")), 0)],
)  # fmt: skip
def test_rigid_count_is_the_scenes(supports, rigid):
    ce = characteristic_equation(scene(*supports))
    assert ce.rigid == rigid == ce.scene.rigid_motions


# ---- 5. mode shapes ------------------------------------------------------------------------
def test_simply_supported_modes_are_sines():
    """Each mode, either spectrum, is w = +-sin(n pi x) normalised like meshsym's modes, and
    theta = (Theta/W) cos(n pi x) with the same factor, Theta/W from the energy's 2x2 system
    (1e-10 of the largest value; seen: 2e-15); the thickness-shear mode (n = 0) has w = 0
    and, normalised by its rotation, theta = 1."""
    rI = sp.Rational(1, 50)
    ce = characteristic_equation(scene((0, "pinned"), (1, "roller"), rhoI=rI))
    reference = simply_supported("vibration", 8, 1, 16, 1, rI, modes=True)
    for k, (omega, n) in enumerate(reference):
        w, theta = ce.shape(k, XS), ce.rotation_shape(k, XS)
        if n == 0:
            assert abs(w).max() < 1e-12
            np.testing.assert_allclose(theta, 1.0, rtol=0, atol=1e-12)
            continue
        kn, lam = n * np.pi, float(omega) ** 2
        factor = normalising_factor(lambda p, kn=kn: np.sin(kn * p), 1.0)
        np.testing.assert_allclose(w, factor * np.sin(kn * XS), rtol=0, atol=1e-10)
        ratio = 16 * kn / (kn**2 + 16 - lam * float(rI))  # kGA k W = (EI k^2 + kGA - lam rhoI) Th
        cosine = factor * ratio * np.cos(kn * XS)
        np.testing.assert_allclose(theta, cosine, rtol=0, atol=1e-10 * max(1, abs(ratio)))


@pytest.mark.parametrize(
    "supports",
    [((0, "clamped"),), ((0, "pinned"), (sp.Rational(2, 5), "clamped"), (1, "guided")),
     ((0, "guided"), (sp.Rational(1, 3), "pinned"), (1, "pinned")), ()],
    ids=["cantilever", "pinned-clamped-guided", "guided-pinned-pinned", "free-free"],
)  # fmt: skip
def test_modes_meet_their_conditions(supports):
    """Held quantities vanish at the supports and the conjugate forces at the free ends, to
    round-off: 1e-12 of the largest value of that component over the member (the state at
    a support is an mpmath value rounded once, the rest float64 from the nearest node)."""
    ce = characteristic_equation(scene(*supports, rhoI=sp.Rational(1, 50)))
    held = {float(x): ms.scene.FIXES[t] for x, t in supports}
    for k in range(4):
        state = ce.state(k, XS)
        scale = np.abs(state).max(axis=1)
        w = ce.shape(k, XS)
        peak = abs(w).max()
        assert peak == pytest.approx(1, abs=1e-15)
        assert w[np.argmax(abs(w) > peak / 2)] > 0  # meshsym's sign rule
        at_ends = ce.state(k, np.array([0.0, 1.0]))
        for x in held:
            here = ce.state(k, np.array([x]))[:, 0]
            for dof, comp in (("displacement", 0), ("rotation", 1)):
                if dof in held[x]:
                    assert abs(here[comp]) < 1e-12 * scale[comp]
        for j, x in enumerate((0.0, 1.0)):
            for dof, force in (("displacement", 3), ("rotation", 2)):
                if dof not in held.get(x, ()):
                    assert abs(at_ends[force, j]) < 1e-12 * scale[force], (k, x, STATE[force])


def test_mode_state_solves_the_first_order_system():
    """The four components are one solution: w' = theta + T_w/kGA and theta' = T_theta/EI,
    by central differences on a fine grid (error h^2/6 w''' ~ 1e-7 of the scale)."""
    ce = characteristic_equation(scene((0, "clamped"), (1, "pinned"), rhoI=sp.Rational(1, 50)))
    h = 1e-5
    xs = np.linspace(0.1, 0.9, 81)
    for k in range(3):
        y = ce.state(k, xs)
        dy = (ce.state(k, xs + h) - ce.state(k, xs - h)) / (2 * h)
        np.testing.assert_allclose(dy[0], y[1] + y[3] / 16, atol=1e-6 * abs(dy[0]).max())
        np.testing.assert_allclose(dy[1], y[2], atol=1e-6 * abs(dy[1]).max())


# ---- 6. no closed form -------------------------------------------------------------------
@pytest.mark.parametrize(
    "change, key",
    [({"kGA": "16 + x"}, "kGA"), ({"rhoI": "1/50 + x/100"}, "rhoI"), ({"EI": "1 + x"}, "EI"),
     ({"rhoA": "1 + x"}, "rhoA")],
)  # fmt: skip
def test_a_varying_coefficient_has_no_closed_form(change, key):
    ce = characteristic_equation(scene((0, "clamped"), **change))
    assert not ce
    assert ce.reason.startswith(f"{key} = ") and "Timoshenko" in ce.reason


def test_buckling_with_a_varying_axial_force_has_no_closed_form():
    ce = characteristic_equation(scene((0, "clamped"), axial_force="1 - x/2"), "buckling")
    assert not ce and ce.reason.startswith("axial_force = ")


def test_buckling_errors_are_kept():
    with pytest.raises(ms.MeshsymError, match="not a compression"):
        characteristic_equation(scene((0, "clamped"), axial_force=-1), "buckling")
    with pytest.raises(ms.MeshsymError):  # a mechanism: no critical load
        characteristic_equation(scene((0, "pinned")), "buckling")
    bar = ms.Scene.from_dict({"problem": "bar", "length": 1, "EA": 1,
                              "support": [{"x": 0, "type": "fixed"}]})  # fmt: skip
    with pytest.raises(ms.MeshsymError, match="does not buckle"):
        characteristic_equation(bar, "buckling")


# ---- 7. the equation and its description ---------------------------------------------------
def test_euler_lagrange_equations_are_timoshenkos():
    ce = characteristic_equation(scene((0, "clamped"), rhoI=sp.Rational(1, 50)))
    x = ms.expressions.x
    w, th = sp.Function("w")(x), sp.Function("theta")(x)
    EI, kGA, rhoA, rhoI, lam = sp.symbols("EI kGA rhoA rhoI lambda")
    textbook = (-kGA * (w.diff(x, 2) - th.diff(x)) - lam * rhoA * w,
                -EI * th.diff(x, 2) - kGA * (w.diff(x) - th) - lam * rhoI * th)  # fmt: skip
    names = {s.name: s for e in ce.ode for s in e.free_symbols}
    for eq, want in zip(ce.ode, textbook, strict=True):
        assert sp.expand(eq.lhs - want.subs({s: names[s.name] for s in want.free_symbols
                                             if s.name in names})) == 0  # fmt: skip


@pytest.mark.parametrize("kind", ["vibration", "buckling"])
def test_equation_and_description_print(kind):
    ce = characteristic_equation(scene((0, "clamped"), (sp.Rational(1, 2), "pinned"), (1, "pinned"),
                                       rhoI=sp.Rational(1, 50) if kind == "vibration" else None),
                                 kind)  # fmt: skip
    assert isinstance(ce, TimoshenkoCharacteristic) and ce
    text = sp.sstr(ce.equation)
    assert "\n" not in text and "Phi1[" in text and "Phi2[" in text
    assert "Phi" in sp.latex(ce.equation)
    lines = ce.describe(roots=2).splitlines()
    assert lines[0] == ce.name and lines[-1].startswith(f"first roots {ce.parameter}:")
    assert len(lines) == 8
    latex = ce.describe(latex=True).splitlines()
    assert len(latex) == 7 and "\\frac" in latex[1]


def test_the_printed_equation_is_the_determinant():
    """Phi1, Phi2 replaced by the closed-form transfer matrices: the printed determinant is
    the determinant the roots solve, up to a sign the ordering of the rows fixes."""
    ce = characteristic_equation(scene((0, "clamped"), (sp.Rational(2, 5), "pinned"), (1, "pinned"),
                                       rhoI=sp.Rational(1, 50)))  # fmt: skip
    with mp.workdps(40):
        lam = mp.mpf(700)
        T1, T2 = ce.transfer(lam, mp.mpf(2) / 5), ce.transfer(lam, mp.mpf(3) / 5)
        values = {}
        for name, T in (("Phi1", T1), ("Phi2", T2)):
            M = sp.MatrixSymbol(name, 4, 4)
            values |= {M[i, j]: sp.Float(mp.nstr(T[i, j], 40), 40)
                       for i in range(4) for j in range(4)}  # fmt: skip
        printed = sp.N(ce.equation.lhs.xreplace(values), 40)
        direct = mp.det(ce.condition_matrix(lam))
        assert abs(abs(mp.mpf(str(printed)) / direct) - 1) < 1e-30
        # and the transfer matrix is exp(A s)
        A = mp.matrix(ce.system.subs("lambda", 700).evalf(40).tolist())
        assert mp.mnorm(ce.transfer(lam, 0.4) - mp.expm(A * mp.mpf(0.4)), 1) < 1e-30


def test_the_float_scan_keeps_the_sign_of_the_determinant():
    """The orthonormalised float64 determinant has the sign of the 30-digit one (times a
    constant sign) at every sample, up to the 8th eigenvalue of a three-span thick beam."""
    ce = characteristic_equation(scene((0, "pinned"), (sp.Rational(1, 3), "pinned"),
                                       (sp.Rational(3, 4), "clamped"), (1, "guided"),
                                       rhoI=sp.Rational(1, 50)))  # fmt: skip
    lams = np.linspace(1.0, 0.99 * ce.eigenvalues(8)[-1], 40)  # not on a root: no sign there
    fast = np.sign(ce.determinant(lams))
    with mp.workdps(ce.working_digits(lams[-1])):
        slow = np.array([float(mp.sign(ce.condition_determinant(lam))) for lam in lams])
    assert abs((fast * slow).sum()) == len(lams)
