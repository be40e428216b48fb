r"""The solution of a collocation solve: nodal unknowns, fields, errors.

:class:`CollocationSolution` has the interface of
:class:`meshsym.numeric.solution.Solution` (``displacement``, ``slope``,
``moment``, ``shear``, ``strain``, ``axial_force``, ``errors``, ``to_dict``,
``reactions``, ``seconds``, ``diagnostics``) and differs in what its
unknowns mean and in where its errors are measured.

**Unknowns.** For the kernel corrections (none, shepard, cspm) they are
particle values :math:`u_J \approx u(x_J)`; for RKPM they are the
coefficients of the MLS functions, as in EFG. In the mixed beam they are w
and M, interleaved node by node.

**Fields between the nodes** are the correction's own approximation with
``self_value="estimate"``: standard SPH's kernel estimate
:math:`\sum_J W(x - x_J)V_J u_J` (whose weights sum to about 1/2 at an end:
eq. 2.5 of Rosca & Leitao), the Shepard interpolant, CSPM's formulas with
the Shepard value at x, and the RK functions. (CSPM's derivatives between
the nodes are therefore only zeroth-order consistent near an end, which is
one reason the errors are measured at the nodes.) In the mixed beam,
:math:`w'' = -M/EI` and :math:`w''' = -M'/EI + M EI'/EI^2` come from the M
field, so ``moment`` is M itself and ``shear`` is M'.

**Errors** (:meth:`CollocationSolution.errors`) are measured *at the
nodes*, where collocation computes its answer: ``l2_rel`` and
``energy_rel`` are discrete L2 norms (trapezoid weights over each segment's
nodes) of the error in u and in the energy derivative (u' for a bar, w''
for a beam) as the scheme itself computes them at the nodes (the derivative
weights with the particle's own value: what the equations used), and
``max_abs`` is the largest nodal error of u (all computed without squaring a
value, :mod:`meshsym.numeric.norms`; where the exact field is zero the error
is absolute: ``l2_abs``, ``energy_abs``). At a node that ends a segment
the exact field is taken from the same side. :meth:`CollocationSolution.field_errors` gives the
continuous norms of :class:`~meshsym.numeric.solution.Solution` of the
fields above (for RKPM the natural comparison with EFG; for the kernel
corrections they also measure the between-node estimate).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from meshsym.errors import MeshsymError
from meshsym.numeric.corrections import derivative_weights, max_derivative, trapezoid_volumes
from meshsym.numeric.norms import error_norms
from meshsym.numeric.solution import Solution, broadcast

__all__ = ["CollocationSolution"]


@dataclass(eq=False)
class CollocationSolution(Solution):
    """A collocation (SPH family) solution; see the module docstring.

    Attributes
    ----------
    segments : tuple of meshsym.numeric.collocation.Segment
        The smooth pieces the member was cut into, each with its nodes.
    unknowns : ndarray
        The solved vector (all fields, interleaved node by node).
    form : meshsym.symbolic.strong_form.StrongForm
        The equations that were collocated.
    """

    segments: tuple = ()
    unknowns: np.ndarray | None = field(default=None, repr=False)
    form: object = field(default=None, repr=False)
    _nodal_errors: dict | None = field(default=None, repr=False)

    # ---- the unknowns of one field on one segment --------------------------------
    def _field(self, seg, name):
        F = len(self.form.fields)
        f = self.form.fields.index(name)
        return self.unknowns[F * seg.offset + f : F * (seg.offset + len(seg.nodes)) : F]

    def _weights(self, seg, xs, n, self_value):
        st = self.settings
        return derivative_weights(
            seg.nodes, xs, st.correction, st.kernel, seg.support, n, st.basis, self_value
        )

    def _segment_derivatives(self, seg, xs, n, self_value):
        """[u, u', ..., u^(n)] of the displacement field at points of one segment."""
        mixed = self.form.fields == ("w", "M")
        if not mixed:
            dw = self._weights(seg, xs, n, self_value)
            u = self._field(seg, self.form.fields[0])
            return [dw.apply(u, k) for k in range(n + 1)]
        # mixed beam: w, w' from the w field; w'' and w''' from M = -EI w''
        dw = self._weights(seg, xs, min(n, 1), self_value)
        w = self._field(seg, "w")
        out = [dw.apply(w, k) for k in range(min(n, 1) + 1)]
        if n >= 2:
            dm = self._weights(seg, xs, min(n - 2, 1), self_value)
            M = self._field(seg, "M")
            S = broadcast(self.stiffness(xs), xs)
            m0 = dm.apply(M, 0)
            out.append(-m0 / S)
            if n >= 3:
                dS = broadcast(self.stiffness_derivative(xs), xs)
                out.append(-dm.apply(M, 1) / S + m0 * dS / S**2)
        return out

    def _check_order(self, n):
        mixed = self.form.fields == ("w", "M")
        top = max_derivative(self.settings.correction)
        available = 3 if mixed else top
        if n > available:
            raise MeshsymError(
                f"derivative {n} of the displacement is not available from correction "
                f"{self.settings.correction!r} (up to {available})"
            )

    def _per_segment(self, x, count, values):
        """``count`` arrays at ``x``, each point's from ``values(segment, points)``.

        A point on a cut belongs to the segment on its right (the last one keeps L).
        """
        x, flat = self._points(x)
        out = [np.empty(flat.shape) for _ in range(count)]
        cuts = np.array([seg.b for seg in self.segments[:-1]])
        which = np.searchsorted(cuts, flat, side="right")
        for k, seg in enumerate(self.segments):
            sel = np.flatnonzero(which == k)
            if sel.size == 0:
                continue
            for o, v in zip(out, values(seg, flat[sel]), strict=True):
                o[sel] = v
        return [o.reshape(x.shape) for o in out]

    def _derivatives(self, x, n):
        self._check_order(n)
        return self._per_segment(
            x, n + 1, lambda seg, pts: self._segment_derivatives(seg, pts, n, "estimate")
        )

    # ---- what collocation computed at the nodes ----------------------------------------
    def nodal_derivative(self, n: int = 0) -> np.ndarray:
        """The n-th derivative at every node as the equations saw it (segment by segment).

        For the kernel corrections n = 0 gives the particle values themselves.
        """
        self._check_order(n)
        return np.concatenate(
            [self._segment_derivatives(s, s.nodes, n, "particle")[n] for s in self.segments]
        )

    def errors(self, exact=None) -> dict:
        """Errors at the nodes (see the module docstring): l2_rel, energy_rel, max_abs."""
        if exact is None:
            if self._nodal_errors is not None:
                return dict(self._nodal_errors)
            from meshsym.numeric.reference import reference

            exact = reference(self.scene)
        m = 1 if self.scene.problem == "bar" else 2
        energy_field = "strain" if m == 1 else "curvature"
        u_num = self.nodal_derivative(0)
        du_num = self.nodal_derivative(m)
        xs = np.concatenate([s.nodes for s in self.segments])
        V = np.concatenate([trapezoid_volumes(s.nodes) for s in self.segments])
        # the last node of a segment sees the exact field from its own (left) side
        left = np.zeros(len(xs), dtype=bool)
        ends = np.cumsum([len(s.nodes) for s in self.segments])[:-1] - 1
        left[ends] = True
        u_ex = _one_sided(exact, "displacement", xs, left)
        du_ex = _one_sided(exact, energy_field, xs, left)

        out = error_norms(
            {"l2": (u_num - u_ex, u_ex), "energy": (du_num - du_ex, du_ex)},
            V,
            np.abs(u_num - u_ex).max(),
        )
        self._nodal_errors = out
        return dict(out)

    def field_errors(self, exact=None) -> dict:
        """Continuous norms of the fields between the nodes (as :meth:`.Solution.errors`)."""
        return Solution.errors(self, exact)

    def to_dict(self, at=None, exact=None) -> dict:
        """The JSON contract of ``meshsym solve --json``, plus ``field_errors``.

        ``errors`` are measured at the nodes (``errors_at: "nodes"``).
        """
        if exact is None:
            from meshsym.numeric.reference import reference

            exact = reference(self.scene)
        out = super().to_dict(at=at, exact=exact)
        out["errors_at"] = "nodes"
        out["field_errors"] = self.field_errors(exact)
        return out


def _one_sided(exact, name, xs, left):
    """The exact field at xs: from the left where ``left``, else from the right."""
    values = broadcast(exact.function(name)(xs), xs).copy()
    if left.any():
        values[left] = broadcast(exact.function(name, side="left")(xs[left]), xs[left])
    return values
