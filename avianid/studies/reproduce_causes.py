"""The report's measured causes and its friction-law comparison.

:func:`friction_law_comparison` runs the guinea fowl on the three stiffnesses under the
three toe friction laws (:data:`avianid.dynamics.contact.FRICTION_LAWS`): take-off, free
flight, peak forces, slip per toe, stutter.  :func:`add_causes` gives every report row
whose verdict is not "yes" a ``cause``: for the inertial sensitivity rows it measures the
alternatives that could explain the paper's figure (the velocity of the whole-body CoM in
free flight, of the trunk CoG and of the hip; angles from the horizontal and from the
vertical; realistic leg masses taken from the body or added to it; the other friction
laws) and names the closest; for the others it states what the row's own measurements
show.  No verdict changes: the paper's text defines none of these alternatives.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..dynamics.contact import FRICTION_LAWS, ground_contact
from ..jobs.ground import run_ground
from ..model.bird import load_bird
from ..simulate import SimulationSettings
from .report_rows import Reproduction

SENSITIVITY_VARIANTS = {
    "doubled body inertia": (dict(slenderness=3.0), 6.0),
    "realistic leg masses": (dict(massive_legs=True), -5.0),
    "CoG +10 %": ("cog+", 2.0),
    "CoG -10 %": ("cog-", 2.0),
}
"""Statement prefix of each inertial sensitivity row -> (load_bird keywords, the paper's
angle change [deg]); "cog+" / "cog-": a shift of +-10 % of the foot length."""

ADAPTIVE_FRICTION_LAWS = ("coulomb",)
"""Friction laws whose runs take the adaptive integrator (Dormand-Prince, contact events
root-found; about 10 times faster than RK4 at 1e-5 s).  The Coulomb runs are compared
only with one another (the law's base run and its inertial variants) and printed only in
the friction-law table and the causes, so nothing of theirs hinges on RK4.  Measured
against RK4 at 1e-5 s: angles within 0.006 deg (RK4's own step halving moves the paper's
firm angle by 0.004 deg), speeds within 0.01 %, slips within 0.02 points of toe length,
the table's peaks within 0.06 % (F_y) and 0.1 % (F_x); some printed last digits of the
table and the causes move.
The paper's law stays RK4: its runs are the paper's and the report rows' (the variants'
changes are taken against the paper's RK4 run); "loaded" refuses the adaptive
integrator (it chatters where a toe unloads)."""


def run_settings(friction: str) -> SimulationSettings:
    """The integration of a cause run under ``friction`` (:data:`ADAPTIVE_FRICTION_LAWS`)."""
    if friction in ADAPTIVE_FRICTION_LAWS:
        return SimulationSettings(integrator="adaptive")
    return SimulationSettings(dt_s=1e-5)


def _velocity(speed, angle_deg):
    a = math.radians(angle_deg)
    return speed * math.cos(a), speed * math.sin(a)


def take_off_velocities(bird, sim) -> dict:
    """{definition: (speed [m/s], angle above the horizontal [deg])} at take-off: the
    whole-body CoM (the paper's), its free flight carried back to take-off, the trunk CoG
    and the hip joint (those two from q, v interpolated linearly between output samples)."""
    import pinocchio as pin

    s = sim.summary
    t = s.take_off_time_s
    q = np.array([np.interp(t, sim.t, sim.q[:, j]) for j in range(sim.q.shape[1])])
    v = np.array([np.interp(t, sim.t, sim.v[:, j]) for j in range(sim.v.shape[1])])
    model, data = bird.model, bird.data
    pin.forwardKinematics(model, data, q, v)
    out = {"CoM": (s.take_off_speed_m_s, s.take_off_angle_deg),
           "CoM in free flight": (s.flight_speed_m_s, s.flight_angle_deg)}
    for name, frame in (("trunk CoG", "body_cog"), ("hip", "hip")):
        fid = model.getFrameId(frame)
        vel = pin.getFrameVelocity(model, data, fid, pin.LOCAL_WORLD_ALIGNED).linear
        out[name] = (math.hypot(vel[0], vel[1]), math.degrees(math.atan2(vel[1], vel[0])))
    return out


class _Runs:
    """Guinea fowl runs, cached by (variant, friction law, stiffness), integrated as
    :func:`run_settings` says."""

    def __init__(self, bird, trial):
        self.bird, self.trial, self.cache = bird, trial, {}

    def bird_of(self, variant):
        if variant is None:
            return self.bird
        if variant in ("cog+", "cog-"):
            shift = (1 if variant == "cog+" else -1) * 0.1 * self.bird.morphology.foot_length_m
            return load_bird("guinea_fowl", "ground", wings=False, cog_shift_m=shift)
        if variant == "legs added":
            morph = self.bird.morphology
            taken = sum(morph.leg_mass_fractions.values())
            return load_bird(morph.scaled(mass=1.0 / (1.0 - taken)), "ground", wings=False,
                             massive_legs=True)
        return load_bird("guinea_fowl", "ground", wings=False, **dict(variant))

    def get(self, variant, friction="paper", stiffness="firm"):
        key = (variant if not isinstance(variant, dict) else tuple(sorted(variant.items())),
               friction, stiffness)
        if key not in self.cache:
            bird = self.bird_of(key[0])
            sim = run_ground(bird, self.trial.motion, ground_contact(stiffness, friction),
                             run_settings(friction)).simulation
            self.cache[key] = (bird, sim)
        return self.cache[key]


def _changes(runs: _Runs, variant, base_variant=None) -> dict:
    """{alternative: (angle change [deg], speed change [-])} of ``variant`` vs the base."""
    out = {}
    vb = take_off_velocities(*runs.get(base_variant))
    vv = take_off_velocities(*runs.get(variant))
    for name in vb:
        (sb, ab), (sv, av) = vb[name], vv[name]
        out[f"{name} from the horizontal"] = (av - ab, sv / sb - 1)
        out[f"{name} from the vertical"] = (-(av - ab), sv / sb - 1)
    for law in FRICTION_LAWS:
        if law == "paper":
            continue
        sb, sv = runs.get(base_variant, law)[1].summary, runs.get(variant, law)[1].summary
        out[f"CoM, {law} friction"] = (sv.take_off_angle_deg - sb.take_off_angle_deg,
                                       sv.take_off_speed_m_s / sb.take_off_speed_m_s - 1)
    return out


def _closest(changes: dict, expected_deg: float, magnitude_only: bool) -> str:
    def miss(item):
        da = item[1][0]
        return abs(abs(da) - abs(expected_deg)) if magnitude_only else abs(da - expected_deg)

    name, (da, ds) = min(changes.items(), key=miss)
    ok = miss((name, (da, ds))) <= 3.0 and abs(ds) < 0.01
    listing = "; ".join(f"{k} {a:+.2f} deg, {100 * s:+.2f} %" for k, (a, s) in changes.items())
    paper = f"{abs(expected_deg):g} deg (either sign)" if magnitude_only else f"{expected_deg:+g} deg"
    best = f"the paper's {paper} is closest to the {name}: {da:+.2f} deg, speed {100 * ds:+.2f} %"
    verdict = ("explained by that definition" if ok else
               "unexplained: no measured definition gives both the paper's angle (within 3 deg) "
               "and speed (< 1 %)")
    return f"{best}; {verdict} (measured: {listing})"


def sensitivity_causes(runs: _Runs) -> dict:
    """{statement prefix: cause} of the inertial sensitivity rows."""
    out = {}
    for prefix, (variant, expected) in SENSITIVITY_VARIANTS.items():
        changes = _changes(runs, variant)
        if prefix == "realistic leg masses":
            sa, sb = runs.get("legs added")[1].summary, runs.get(None)[1].summary
            changes["CoM, leg masses added to the body's"] = (
                sa.take_off_angle_deg - sb.take_off_angle_deg,
                sa.take_off_speed_m_s / sb.take_off_speed_m_s - 1)
        out[prefix] = _closest(changes, expected, magnitude_only=prefix.startswith("CoG"))
    return out


def friction_law_comparison(runs: _Runs, paper_runs: dict) -> list[dict]:
    """One dict per (stiffness, friction law): take-off, flight, peaks, slip, stutter."""
    table = []
    for stiffness in ("soft", "firm", "hard"):
        for law in FRICTION_LAWS:
            if law == "paper" and stiffness in paper_runs:
                sim = paper_runs[stiffness].simulation
            else:
                sim = runs.get(None, law, stiffness)[1]
            s = sim.summary
            table.append(dict(
                stiffness=stiffness, friction=law, take_off_time_s=s.take_off_time_s,
                take_off_speed_m_s=s.take_off_speed_m_s, take_off_angle_deg=s.take_off_angle_deg,
                flight_start_time_s=s.flight_start_time_s, flight_speed_m_s=s.flight_speed_m_s,
                flight_angle_deg=s.flight_angle_deg,
                peak_vertical_force_over_weight=s.peak_vertical_force_over_weight,
                peak_horizontal_force_over_weight=s.peak_horizontal_force_over_weight,
                max_slip_per_toe_over_toe_length=s.max_slip_per_toe_over_toe_length,
                stutters=len(s.stutter_times_s)))
    return table


def _f(x, fmt):
    return "n/a" if x is None else format(x, fmt)


def friction_markdown(table: list[dict]) -> list[str]:
    """REPORT.md lines of the friction-law comparison."""
    lines = ["", "## contact friction laws (beyond the paper), guinea fowl, RK4 1e-5 s "
             "(coulomb: adaptive)", "",
             "paper: the damper while a toe is below the surface (the paper's, every row above); "
             "loaded: only while the normal force is positive; coulomb: saturated at mu f_n, "
             "mu = 1. The coulomb runs take the adaptive integrator (Dormand-Prince, contact events "
             "root-found), the others RK4 at 1e-5 s. Flight: the free-flight CoM velocity carried "
             "back to the take-off instant. "
             "Peaks located at the integration steps and the contact events.", "",
             "| ground | friction | take-off [s] | speed [m/s] | angle [deg] | flight start [s] | "
             "flight speed [m/s] | flight angle [deg] | peak F_y/mg | peak abs F_x/mg | "
             "slip per toe [% toe] | stutters |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in table:
        slip = ", ".join(f"{k} {100 * v:.2f}" for k, v in (r["max_slip_per_toe_over_toe_length"] or {}).items())
        lines.append(
            f"| {r['stiffness']} | {r['friction']} | {_f(r['take_off_time_s'], '.5f')} | "
            f"{_f(r['take_off_speed_m_s'], '.4f')} | {_f(r['take_off_angle_deg'], '.2f')} | "
            f"{_f(r['flight_start_time_s'], '.5f')} | {_f(r['flight_speed_m_s'], '.4f')} | "
            f"{_f(r['flight_angle_deg'], '.2f')} | {_f(r['peak_vertical_force_over_weight'], '.2f')} | "
            f"{_f(r['peak_horizontal_force_over_weight'], '.1f')} | {slip} | {r['stutters']} |")
    return lines


_OTHER_CAUSES = {
    "take-off follows the 5th frame (frames 0.02 s apart)":
        "a reconstruction target it did not meet (the trial file's target_take_off_time_max_s "
        "says NOT MET): on soft ground the springs keep the toes loaded past 0.10 s, 8 ms "
        "after firm ground's take-off; the kinematics were fitted to the other targets",
    "aerodynamic forces change the reactions by < 1 %":
        "unexplained: measured with the blade-element model on an assumed planform (the paper's "
        "wing geometry is not published); the change is the model's, not a definition",
    "faster TMT extension in the final phase delays toe-off":
        "the reconstruction's kinematics: the flat-foot prediction of a_y = -g (no contact "
        "dynamics) also moves earlier with the rate factor ({pred}), so the contact model does "
        "not cause it; unexplained against the paper's measured kinematics",
    "... because the acceleration reaches -g later":
        "as the row above: the flat-foot prediction moves earlier too ({pred})",
    "... converging as the gains rise (implied)":
        "the lowest gains are not yet in the converging range: the speed and angle differences "
        "do not both fall until the third gain, and fall at every step after it (the row's own "
        "numbers)",
    "cost of the stutter-free compliance in take-off speed and angle":
        "the paper gives no figure: a measurement beyond the paper, nothing to explain",
    "more articulated joints and contact points would alleviate the rocking force peaks":
        "measured in the row: a stiff articulated foot adds a contact switch and raises the "
        "peak, only the softest foot lowers it; the paper states it as an expectation",
}


SLIP_STATEMENT = "the friction damper keeps the toes' slip under 1 % of the toe length"
"""The slip row's statement (paper sec. 3)."""


def _slip_cause(table: list[dict]) -> str:
    def worst(r):
        per = r["max_slip_per_toe_over_toe_length"] or {}
        name = max(per, key=per.get) if per else "n/a"
        return f"{name} {100 * per.get(name, float('nan')):.2f} %"

    under = sorted({f"{r['friction']} on {r['stiffness']}" for r in table
                    if max((r["max_slip_per_toe_over_toe_length"] or {"": 1.0}).values()) < 0.01})
    listing = "; ".join(f"{r['friction']} {r['stiffness']}: {worst(r)}" for r in table)
    return ("the damper is viscous, so a toe slides while it is loaded and moving; the soft "
            "ground's long, light front-toe contact slips most. Under 1 %: "
            f"{', '.join(under) or 'none'} (measured worst toe: {listing})")


def add_causes(rep: Reproduction, runs: _Runs) -> None:
    """Set the ``cause`` of every row whose verdict is not "yes" (rows are replaced)."""
    sens = sensitivity_causes(runs)
    mod = rep.results.get("modulation")
    pred = ""
    if mod is not None:
        pred = ", ".join(f"x{r['factor']:g}: {r.get('predicted_minus_g_time_s', float('nan')):.4g} s"
                         for r in mod["tmt_rate_scale"] if "error" not in r)
    for i, row in enumerate(rep.rows):
        if row.agrees is not None and row.agrees:
            continue
        cause = next((c for p, c in sens.items() if row.statement.startswith(p)), None)
        if cause is None and row.statement == SLIP_STATEMENT:
            cause = _slip_cause(rep.results.get("friction_laws") or [])
        if cause is None:
            cause = next((c.format(pred=pred) for s, c in _OTHER_CAUSES.items()
                          if row.statement == s), None)
        if cause is None:
            cause = "unexplained: no alternative measured for this row"
        rep.rows[i] = replace(row, cause=cause)


def causes_and_friction(rep: Reproduction, bird, trial, *, runs: _Runs | None = None) -> None:
    """The friction-law comparison (``rep.results["friction_laws"]``) and every row's cause.

    runs: the runs' table, possibly holding runs made elsewhere (the parallel reproduction's
        workers); the ones it lacks are run here."""
    runs = _Runs(bird, trial) if runs is None else runs
    paper = rep.results["ground"][1]
    runs.cache[(None, "paper", "firm")] = (bird, paper["firm"].simulation)
    rep.results["friction_laws"] = friction_law_comparison(runs, paper)
    add_causes(rep, runs)
