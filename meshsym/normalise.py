"""How mode shapes are normalised, numeric and exact alike.

A mode is defined up to a factor. meshsym scales every mode shape so that its
largest magnitude over the member is 1, and signs it so that the first sample
(from x = 0) whose magnitude exceeds one half is positive: a rule that does
not depend on which of two equal extremes round-off makes the larger, so a
computed shape and its exact counterpart come out with the same sign.

A Timoshenko beam's mode has two fields, w and theta, scaled by one factor
(:func:`mode_factor`): w's, unless the mode hardly moves w at all. The
thickness-shear modes (w = 0, the cross-sections rocking, e.g. omega^2 =
kGA/rhoI of a simply supported beam) have a deflection that is round-off, so
they are normalised by theta instead: its largest magnitude is 1.
"""

from __future__ import annotations

import numpy as np

__all__ = ["DEFLECTION_TOL", "SAMPLES", "mode_factor", "normalising_factor"]

#: Equally spaced samples on [0, L] on which the largest magnitude is taken.
SAMPLES = 2001

#: A mode whose largest |w| is below this times L max|theta| counts as having no deflection.
DEFLECTION_TOL = 1e-8


def normalising_factor(shape, length: float) -> float:
    """The factor that normalises ``shape`` (a function of x arrays) as the module says."""
    xs = np.linspace(0.0, float(length), SAMPLES)
    values = np.asarray(shape(xs), dtype=float)
    peak = float(np.abs(values).max())
    if not peak > 0 or not np.isfinite(peak):
        return 1.0
    first = values[np.argmax(np.abs(values) > peak / 2)]
    return float(np.sign(first)) / peak


def mode_factor(deflection, rotation, length: float) -> float:
    """One factor for both fields of a mode (the module docstring); ``rotation`` may be None."""
    if rotation is None:
        return normalising_factor(deflection, length)
    xs = np.linspace(0.0, float(length), SAMPLES)
    w = float(np.abs(np.asarray(deflection(xs), dtype=float)).max())
    theta = float(np.abs(np.asarray(rotation(xs), dtype=float)).max())
    if w >= DEFLECTION_TOL * float(length) * theta:
        return normalising_factor(deflection, length)
    return normalising_factor(rotation, length)
