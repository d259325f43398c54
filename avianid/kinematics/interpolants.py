"""How much the interpolant between knots moves the joint accelerations.

A ``sampling: knots`` file fixes the joint angles at its knots only; between them the
interpolant decides, and the accelerations (hence the forces) follow it.  Through densely,
exactly sampled smooth motion the cubic (the paper's) and the quintic agree closely (on
sinusoids sampled at 1 kHz their accelerations differ by 1.3e-3 of the peak, at the ends,
where the cubic is coarsest); through
sparse digitised knots they do not (on the bundled reconstructions, 15-odd knots 10 ms
apart, by 0.7 to 3.6 times the peak acceleration), and the quintic overshoots more.  A job
run with the quintic through knots where the two disagree by more than
:data:`QUINTIC_DISAGREEMENT_WARNING` of the peak says so (:func:`quintic_warnings`).
"""

from __future__ import annotations

import numpy as np

QUINTIC_DISAGREEMENT_WARNING = 0.1
"""Largest acceleration disagreement between the quintic and the cubic through a file's
knots, as a fraction of the cubic's peak |acceleration| of the joint, that a quintic run
accepts without a warning."""

SAMPLES_PER_INTERVAL = 20
"""Evaluation points per knot interval for the comparison."""


def acceleration_disagreement(kf) -> dict[str, float]:
    """Per joint of the knots file ``kf`` (a :class:`avianid.kinematics.csv_file.KinematicsFile`
    with ``sampling: knots`` and at least 6 rows): max |a_quintic - a_cubic| over the knots'
    span, divided by the cubic's max |a| there (0 for a joint the cubic does not
    accelerate and the quintic neither; inf where only the quintic does)."""
    cubic = kf.motion(interpolation="cubic")
    quintic = kf.motion(interpolation="quintic")
    t = np.asarray(kf.t, dtype=float)
    grid = np.linspace(t[0], t[-1], SAMPLES_PER_INTERVAL * (len(t) - 1) + 1)
    a_c = cubic.evaluate(grid)[2]
    a_q = quintic.evaluate(grid)[2]
    out = {}
    for j, name in enumerate(cubic.joint_names):
        peak = float(np.max(np.abs(a_c[:, j])))
        diff = float(np.max(np.abs(a_q[:, j] - a_c[:, j])))
        out[name] = diff / peak if peak > 0.0 else (0.0 if diff == 0.0 else float("inf"))
    return out


def quintic_warnings(trial) -> list[str]:
    """[a warning] where ``trial`` (an :class:`avianid.kinematics.trials.Trial`) runs the
    quintic through knots whose cubic and quintic accelerations disagree by more than
    :data:`QUINTIC_DISAGREEMENT_WARNING` of the peak, else []."""
    if trial.interpolation != "quintic":
        return []
    worst = acceleration_disagreement(trial.file)
    joint = max(worst, key=worst.get)
    if worst[joint] <= QUINTIC_DISAGREEMENT_WARNING:
        return []
    t = np.asarray(trial.file.t, dtype=float)
    spacing = float(np.median(np.diff(t)))
    return [f"the quintic through these {len(t)} knots ({1e3 * spacing:.3g} ms apart) gives joint "
            f"accelerations that differ from the cubic's by up to {100 * worst[joint]:.0f} % of "
            f"their peak ({joint}): the knots do not fix the accelerations, and the forces follow "
            "the interpolant; for sparse knots use the cubic (--interpolation cubic), for noisy "
            "dense samples 'sampling: dense' with --cutoff-hz"]
