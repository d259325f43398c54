"""Quasi-steady blade-element aerodynamics of the wings (paper section 3, footnote 5).

Each wing segment (humerus, forearm, hand; ``avianid.model.urdf``) is cut into strips along its
span.  Every strip is a 2-D aerofoil section that sees the local air velocity

    u = wind - v_strip            (world frame; still air unless a wind is given)

with its spanwise component removed (the "independence principle" of blade-element
theory).  With the strip's unit chord direction c (trailing edge -> leading edge), upper-
surface normal n and span direction s = c x n (so n = s x c), the angle of attack and the
force per strip are

    alpha = atan2(u.n, -u.c)                          in (-pi, pi]
    F     = 1/2 rho |u| c_chord ds (C_L(alpha) (u x s) + C_D(alpha) u)    (u spanwise-free)

i.e. lift C_L q c ds perpendicular to the local flow in the section plane (towards +n at
small positive alpha) and drag C_D q c ds along the flow, q = 1/2 rho |u|^2.  Written
this way the force is exactly zero when the flow is zero (no division by |u|).

Section coefficients (:func:`aerofoil_coefficients`): attached flow below stall blended
smoothly into a flat plate above it.  The blending weight is sigma of Beard & McLain (2012,
*Small Unmanned Aircraft: Theory and Practice*, eq. 4.10), w = 1 - sigma, written here in
an overflow-free form; their post-stall lift 2 sign(a) sin^2(a) cos(a) (eq. 4.9) is replaced
by the flat plate of normal-force coefficient 2 sin(alpha), and their drag (eq. 4.11) is
blended too so that it reaches the plate's value at high incidence::

    w(alpha) = expit(M (alpha_s - alpha)) * expit(M (alpha_s + alpha))   (~1 attached, ~0 stalled)
    C_L = w a alpha + (1 - w) 2 sin(alpha) cos(alpha)
    C_D = C_D0 + w k (a alpha)^2 + (1 - w) 2 sin^2(alpha)

* a = 2 pi AR / (AR + 2): the thin-aerofoil slope a0 = 2 pi reduced for finite span by
  Prandtl's lifting-line result for an elliptic load, a0 / (1 + a0 / (pi AR)); this is
  the only induced-flow effect modelled (no wake or induced-velocity field is computed,
  unlike the paper's model, which also derives the induced flow).
* k = 1 / (pi e AR): induced drag of the attached-flow lift.
* flat plate above stall: normal force only, coefficient 2 sin(alpha), giving
  C_L = 2 sin cos and C_D = 2 sin^2, so C_D(90 deg) = 2 + C_D0 (a two-dimensional plate
  normal to the flow has C_D ~ 2; recalled, Hoerner 1965).
* A smooth blend (instead of a hard switch at alpha_s) was chosen so that the forces are
  continuous in the state, which adaptive integrators and event location need; with the
  default M = 50 /rad the attached-flow weight is > 0.9998 below 5 deg and < 2e-4 above
  25 deg.  As |alpha| -> pi (flow from the trailing edge, e.g. a folded forearm whose
  chord points backwards) the flat-plate terms govern and go smoothly to drag C_D0.

Geometry (:class:`WingAeroParams`): a linearly tapered planform over the extended wing,
root chord at the shoulder, tip chord at the hand tip, mean chord 2 R / AR (AR = (2 R)^2
over the area of both wings placed root to root; R = wing length).  A strip keeps its
chord whatever the joint angles, so a flexed wing is treated as if its feathers did not
fold or overlap (an overestimate of the flexed wing's area).  Each strip's force acts on
the segment axis (the bone line), not at the quarter chord behind it.  Body drag is not
modelled.

Frames (Pinocchio): :func:`aero_external_forces` returns, for every joint i, the resultant
aerodynamic force on the link(s) moved by joint i, as ``pin.Force(f, m)`` expressed in
joint i's LOCAL frame (``data.oMi[i]``): f = R_i^T sum F_k, m = sum p_k x (R_i^T F_k) about
the joint origin, p_k the strip point in that frame.  This is what
``pin.rnea(model, data, q, v, a, fext)`` expects: the result equals
``rnea(q, v, a) - sum_k J_k^T F_k`` (J_k the world-aligned point Jacobian), which the
tests check.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..conventions import WING_SEGMENTS, WING_SIDES
from ..errors import InputError
from ..model.bird import BirdModel

__all__ = [
    "ISA_SEA_LEVEL_DENSITY",
    "WingAeroParams",
    "WingStrips",
    "aerofoil_coefficients",
    "aero_external_forces",
    "aero_generalised_forces",
    "aero_support_wrench",
    "aero_wrench_world",
    "strip_forces",
    "wing_strip_kinematics",
]

ISA_SEA_LEVEL_DENSITY = 1.225
"""Air density of the ISO 2533 International Standard Atmosphere at sea level [kg/m^3]."""


@dataclass(frozen=True)
class WingAeroParams:
    """Blade-element wing model.  Sources: "ISA" is a standard; "assumed" means no source
    was available for the species and the value is a plausible placeholder.

    aspect_ratio: (2 R)^2 / (area of both wings) [1]; assumed 6, the middle of the
        5-7 range of dove and pigeon wings (recalled, not checked in a source).  Sets the
        mean chord 2 R / AR, the lift slope and the induced drag.
    taper_ratio: tip chord / root chord of the linear planform [1], in (0, 1]; assumed 0.5.
    air_density_kg_m3: [kg/m^3]; 1.225, ISA sea level.
    strips_per_segment: strips on each of the six wing segments [1]; numerical (midpoint
        rule: exact for a still wing in a uniform flow, O(1/n^2) otherwise).
    stall_angle_rad: |alpha| where attached flow gives way to the flat plate [rad];
        assumed 15 deg, typical of low-Reynolds-number (1e4-1e5) bird wings.
    stall_transition_rate_per_rad: sharpness M of the stall blend [1/rad]; assumed 50,
        the value of Beard & McLain's example aircraft.
    profile_drag_coefficient: C_D0 [1]; assumed 0.03 for a bird wing section at
        Re ~ 1e4.
    span_efficiency: Oswald factor e in k = 1 / (pi e AR) [1]; assumed 0.9.
    wind_velocity_world: velocity of the air in the world frame [m/s]; (0, 0, 0) = still
        air.  A bird flying forward at U in still air sees the same flow as a bird held
        still in a wind (-U, 0, 0).
    """

    aspect_ratio: float = 6.0
    taper_ratio: float = 0.5
    air_density_kg_m3: float = ISA_SEA_LEVEL_DENSITY
    strips_per_segment: int = 5
    stall_angle_rad: float = math.radians(15.0)
    stall_transition_rate_per_rad: float = 50.0
    profile_drag_coefficient: float = 0.03
    span_efficiency: float = 0.9
    wind_velocity_world: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self):
        src = "WingAeroParams"
        positive = ("aspect_ratio", "taper_ratio", "air_density_kg_m3", "stall_angle_rad",
                    "stall_transition_rate_per_rad", "span_efficiency")
        for name in (*positive, "profile_drag_coefficient"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real) \
                    or not math.isfinite(value):
                raise InputError("must be a finite number", source=src, field=name, value=value)
        for name in positive:
            if getattr(self, name) <= 0:
                raise InputError("must be > 0", source=src, field=name, value=getattr(self, name))
        if self.taper_ratio > 1:
            raise InputError("tip chord / root chord must be in (0, 1]", source=src,
                             field="taper_ratio", value=self.taper_ratio)
        if self.span_efficiency > 1:
            raise InputError("Oswald efficiency must be in (0, 1]", source=src,
                             field="span_efficiency", value=self.span_efficiency)
        if self.profile_drag_coefficient < 0:
            raise InputError("must be >= 0", source=src, field="profile_drag_coefficient",
                             value=self.profile_drag_coefficient)
        if not (0 < self.stall_angle_rad < math.pi / 2):
            raise InputError("must be in (0, pi/2) rad (did you give degrees?)", source=src,
                             field="stall_angle_rad", value=self.stall_angle_rad)
        n = self.strips_per_segment
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise InputError("must be an integer >= 1", source=src, field="strips_per_segment",
                             value=n)
        try:
            wind = tuple(self.wind_velocity_world)
        except TypeError:
            wind = ()
        if len(wind) != 3 or not all(isinstance(w, numbers.Real) and not isinstance(w, bool)
                                     and math.isfinite(w) for w in wind):
            raise InputError("must be three finite numbers (x, y, z) [m/s]", source=src,
                             field="wind_velocity_world", value=self.wind_velocity_world)
        object.__setattr__(self, "wind_velocity_world", tuple(float(w) for w in wind))
        object.__setattr__(self, "strips_per_segment", int(n))

    @property
    def lift_slope_per_rad(self) -> float:
        """a = 2 pi AR / (AR + 2) [1/rad]: thin aerofoil with the finite-span reduction."""
        return 2.0 * math.pi * self.aspect_ratio / (self.aspect_ratio + 2.0)

    @property
    def induced_drag_factor(self) -> float:
        """k = 1 / (pi e AR) [1]."""
        return 1.0 / (math.pi * self.span_efficiency * self.aspect_ratio)

    def chords_m(self, wing_length_m: float) -> tuple[float, float]:
        """(root chord, tip chord) [m] of a wing of length R: mean chord 2 R / AR."""
        mean = 2.0 * wing_length_m / self.aspect_ratio
        root = 2.0 * mean / (1.0 + self.taper_ratio)
        return root, self.taper_ratio * root


def aerofoil_coefficients(alpha: np.ndarray | float, params: WingAeroParams
                          ) -> tuple[np.ndarray, np.ndarray]:
    """Section lift and drag coefficients (C_L, C_D) [1] at angle of attack ``alpha`` [rad]
    (any shape; meaningful in [-pi, pi]).  Model: the module docstring."""
    alpha = np.asarray(alpha, dtype=float)
    m, a_s = params.stall_transition_rate_per_rad, params.stall_angle_rad
    from scipy.special import expit

    w = expit(m * (a_s - alpha)) * expit(m * (a_s + alpha))
    attached_cl = params.lift_slope_per_rad * alpha
    s, c = np.sin(alpha), np.cos(alpha)
    cl = w * attached_cl + (1.0 - w) * 2.0 * s * c
    cd = (params.profile_drag_coefficient + w * params.induced_drag_factor * attached_cl ** 2
          + (1.0 - w) * 2.0 * s * s)
    return cl, cd


def strip_forces(strip_velocities_world: np.ndarray, chord_dirs_world: np.ndarray,
                 span_dirs_world: np.ndarray, chords: np.ndarray, widths: np.ndarray,
                 params: WingAeroParams) -> np.ndarray:
    """Aerodynamic force on each of k strips, (k, 3) [N], world frame.

    strip_velocities_world: (k, 3) velocity of each strip's point [m/s].
    chord_dirs_world: (k, 3) unit chord directions, trailing edge -> leading edge.
    span_dirs_world: (k, 3) unit span directions, orthogonal to the chord and oriented so
        that span x chord is the upper-surface normal (for the wing links of
        ``avianid.model.urdf`` this is the link's +z axis on both sides: root -> tip on the left
        wing, tip -> root on the right).
    chords: (k,) chord lengths [m]; widths: (k,) spanwise strip widths ds [m].

    Pure; directions are not re-normalised or checked (this runs inside integration loops).
    The uniform wind comes from ``params.wind_velocity_world``.
    """
    normals = _cross(span_dirs_world, chord_dirs_world)
    return _section_forces(strip_velocities_world, chord_dirs_world, normals, chords, widths,
                           params)


def _section_forces(vel, chord, normal, chords, widths, params: WingAeroParams) -> np.ndarray:
    """strip_forces with the upper-surface normals given.  Only the flow components along
    chord and normal enter, which drops the spanwise component (independence principle);
    the lift direction u x s is then u_n c - u_c n."""
    u = np.asarray(params.wind_velocity_world) - vel
    uc = np.einsum("ki,ki->k", u, chord)
    un = np.einsum("ki,ki->k", u, normal)
    cl, cd = aerofoil_coefficients(np.arctan2(un, -uc), params)
    scale = 0.5 * params.air_density_kg_m3 * np.sqrt(uc * uc + un * un) * chords * widths
    return ((scale * (cl * un + cd * uc))[:, None] * chord
            + (scale * (cd * un - cl * uc))[:, None] * normal)


# ---------------------------------------------------------------------------------------
# Strips on the Pinocchio model
# ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class _Layout:
    """Configuration-independent strip geometry: k strips on the six wing links."""

    joint_ids: np.ndarray       # (k,) joint moving each strip
    link_joints: tuple[int, ...]  # distinct joints (python ints for Pinocchio), strip order
    points_local: np.ndarray    # (k, 3) strip point in its joint frame [m]
    chord_local: np.ndarray     # (k, 3)
    span_local: np.ndarray      # (k, 3)
    normal_local: np.ndarray    # (k, 3) span x chord
    chords: np.ndarray          # (k,) [m]
    widths: np.ndarray          # (k,) [m]

    @property
    def n_strips(self) -> int:
        return self.joint_ids.shape[0]

    @property
    def strips_per_link(self) -> int:
        return self.n_strips // len(self.link_joints)


_LAYOUTS: dict[tuple, tuple[BirdModel, _Layout]] = {}
_LAYOUT_CACHE_SIZE = 8


def _layout(bird: BirdModel, params: WingAeroParams) -> _Layout:
    """The strip layout of (bird, params), cached: it costs more than a force evaluation.
    The cache holds the bird itself, so its id cannot be reused while the entry lives;
    the key has only the parameters that shape the layout (not the wind or coefficients)."""
    key = (id(bird), params.aspect_ratio, params.taper_ratio, params.strips_per_segment)
    hit = _LAYOUTS.get(key)
    if hit is not None and hit[0] is bird:
        return hit[1]
    layout = _build_layout(bird, params)
    if len(_LAYOUTS) >= _LAYOUT_CACHE_SIZE:
        _LAYOUTS.pop(next(iter(_LAYOUTS)))
    _LAYOUTS[key] = (bird, layout)
    return layout


def _build_layout(bird: BirdModel, params: WingAeroParams) -> _Layout:
    model = bird.model
    names = [f"{side}_{seg}" for side in WING_SIDES for seg in WING_SEGMENTS]
    present = [model.existFrame(n) for n in names]
    n = params.strips_per_segment
    if not any(present):
        empty = np.zeros((0, 3))
        return _Layout(np.zeros(0, dtype=int), (), empty, empty, empty, empty,
                       np.zeros(0), np.zeros(0))
    if not all(present) or bird.morphology is None:
        raise InputError("wing aerodynamics needs a bird with both three-segment wings and "
                         "its morphology; load it with load_bird(species, ..., wings=True)",
                         field="wings")
    lengths = bird.morphology.wing_segment_lengths_m
    wing_length = float(sum(lengths))
    c_root, c_tip = params.chords_m(wing_length)
    frac = (np.arange(n) + 0.5) / n
    joint_ids, link_joints, pts, chd, spn, nrm, chords, widths = ([] for _ in range(8))
    for name in names:
        side = name.split("_", 1)[0]
        zsign = 1.0 if side == "left" else -1.0
        seg = WING_SEGMENTS.index(name.split("_", 1)[1])
        frame = model.frames[model.getFrameId(name)]
        R, p0 = frame.placement.rotation, frame.placement.translation
        r_local = frac * lengths[seg]
        r_wing = sum(lengths[:seg]) + r_local  # distance from the shoulder, wing extended
        local = np.zeros((n, 3))
        local[:, 2] = zsign * r_local
        pts.append(local @ R.T + p0)
        chd.append(np.tile(R[:, 0], (n, 1)))
        spn.append(np.tile(R[:, 2], (n, 1)))
        nrm.append(np.tile(R[:, 1], (n, 1)))  # y = z x x
        chords.append(c_root + (c_tip - c_root) * r_wing / wing_length)
        widths.append(np.full(n, lengths[seg] / n))
        joint_ids.append(np.full(n, frame.parentJoint, dtype=int))
        link_joints.append(frame.parentJoint)
    return _Layout(np.concatenate(joint_ids), tuple(int(j) for j in link_joints),
                   np.concatenate(pts), np.concatenate(chd), np.concatenate(spn),
                   np.concatenate(nrm), np.concatenate(chords), np.concatenate(widths))


@dataclass(frozen=True)
class WingStrips:
    """The wing strips at one configuration (k strips; k = 6 x strips_per_segment, or 0
    for a wingless model).

    joint_ids: (k,) Pinocchio joint moving each strip.
    points_local: (k, 3) strip point in that joint's frame [m].
    points_world: (k, 3) [m]; velocities_world: (k, 3) [m/s] of those points.
    chord_dirs_world, span_dirs_world: (k, 3) unit vectors (conventions of
        :func:`strip_forces`).
    rotations_world: (k, 3, 3) rotation of each strip's joint frame to the world.
    chords_m: (k,) [m]; widths_m: (k,) spanwise widths [m].
    """

    joint_ids: np.ndarray
    points_local: np.ndarray
    points_world: np.ndarray
    velocities_world: np.ndarray
    chord_dirs_world: np.ndarray
    span_dirs_world: np.ndarray
    rotations_world: np.ndarray
    chords_m: np.ndarray
    widths_m: np.ndarray

    def __post_init__(self):
        k = self.joint_ids.shape[0]
        shapes = {"joint_ids": (k,), "points_local": (k, 3), "points_world": (k, 3),
                  "velocities_world": (k, 3), "chord_dirs_world": (k, 3),
                  "span_dirs_world": (k, 3), "rotations_world": (k, 3, 3),
                  "chords_m": (k,), "widths_m": (k,)}
        for name, shape in shapes.items():
            if getattr(self, name).shape != shape:
                raise InputError(f"shape {getattr(self, name).shape}, expected {shape}",
                                 source="WingStrips", field=name)


def _full_state(bird: BirdModel, q, v) -> tuple[np.ndarray, np.ndarray]:
    q = np.asarray(q, dtype=float)
    v = np.asarray(v, dtype=float)
    if q.shape != (bird.model.nq,) or v.shape != (bird.model.nv,):
        raise InputError(f"q and v must have shapes ({bird.model.nq},) and ({bird.model.nv},),"
                         f" got {q.shape} and {v.shape}", field="q")
    return q, v


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (k, 3) arrays (np.cross is several times slower here)."""
    return a[:, _I1] * b[:, _I2] - a[:, _I2] * b[:, _I1]


_I1 = np.array([1, 2, 0])
_I2 = np.array([2, 0, 1])


def _state(bird: BirdModel, layout: _Layout, q: np.ndarray, v: np.ndarray):
    """World-frame strip state at (q, v): R (k,3,3) of each strip's joint frame, then
    points, velocities, chord, span and normal directions (k,3).  Strips are stored link by
    link, n per link, so each link's placement and twist repeat n times."""
    data = bird.data
    pin.forwardKinematics(bird.model, data, q, v)
    n = layout.strips_per_link
    H = np.repeat(np.array([data.oMi[j].homogeneous for j in layout.link_joints]), n, axis=0)
    V = np.repeat(np.array([data.v[j].vector for j in layout.link_joints]), n, axis=0)
    R = H[:, :3, :3]
    p = layout.points_local
    v_local = V[:, :3] + _cross(V[:, 3:], p)  # point velocity from the link's twist
    rot = lambda x: np.einsum("kij,kj->ki", R, x)  # noqa: E731
    return (R, H[:, :3, 3] + rot(p), rot(v_local), rot(layout.chord_local),
            rot(layout.span_local), rot(layout.normal_local))


def _forces(layout: _Layout, state, params: WingAeroParams) -> np.ndarray:
    _, _, vel, chord, _, normal = state
    return _section_forces(vel, chord, normal, layout.chords, layout.widths, params)


def wing_strip_kinematics(bird: BirdModel, q: np.ndarray, v: np.ndarray,
                          params: WingAeroParams) -> WingStrips:
    """Positions, velocities and directions of the wing strips at (q, v) (full model
    vectors, (nq,) and (nv,)).  Runs ``pin.forwardKinematics`` on ``bird.data``."""
    q, v = _full_state(bird, q, v)
    layout = _layout(bird, params)
    if layout.n_strips == 0:
        z = np.zeros((0, 3))
        return WingStrips(layout.joint_ids, z, z, z, z, z, np.zeros((0, 3, 3)), np.zeros(0),
                          np.zeros(0))
    R, pts, vel, chord, span, _ = _state(bird, layout, q, v)
    return WingStrips(joint_ids=layout.joint_ids, points_local=layout.points_local,
                      points_world=pts, velocities_world=vel, chord_dirs_world=chord,
                      span_dirs_world=span, rotations_world=R, chords_m=layout.chords,
                      widths_m=layout.widths)


def aero_external_forces(bird: BirdModel, q: np.ndarray, v: np.ndarray,
                         params: WingAeroParams) -> list[pin.Force]:
    """Aerodynamic forces as Pinocchio external forces: a list of ``model.njoints``
    ``pin.Force``, entry i in joint i's LOCAL frame about its origin (zero for non-wing
    joints), ready for ``pin.rnea(model, data, q, v, a, fext)`` or ``pin.aba``.  Runs
    ``pin.forwardKinematics`` on ``bird.data`` (placements valid afterwards)."""
    q, v = _full_state(bird, q, v)
    fext = [pin.Force.Zero() for _ in range(bird.model.njoints)]
    layout = _layout(bird, params)
    if layout.n_strips == 0:
        return fext
    state = _state(bird, layout, q, v)
    f_local = np.einsum("kji,kj->ki", state[0], _forces(layout, state, params))  # R^T F
    wrench = np.concatenate([f_local, _cross(layout.points_local, f_local)], axis=1)
    per_link = wrench.reshape(len(layout.link_joints), layout.strips_per_link, 6).sum(axis=1)
    for j, w in zip(layout.link_joints, per_link, strict=True):
        fext[j] = pin.Force(w)
    return fext


def aero_wrench_world(bird: BirdModel, q: np.ndarray, v: np.ndarray, params: WingAeroParams,
                      point_world=(0.0, 0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """Total aerodynamic force (3,) [N] and its moment (3,) [N m] about ``point_world``
    (3,) [m], both in the world frame (M_z positive nose-up)."""
    q, v = _full_state(bird, q, v)
    layout = _layout(bird, params)
    if layout.n_strips == 0:
        return np.zeros(3), np.zeros(3)
    state = _state(bird, layout, q, v)
    forces = _forces(layout, state, params)
    r = state[1] - np.asarray(point_world, dtype=float)
    return forces.sum(axis=0), _cross(r, forces).sum(axis=0)


def aero_generalised_forces(bird: BirdModel, trajectory, params: WingAeroParams, *,
                            contact_pose=(0.0, 0.0, 0.0), source: str = "trajectory") -> np.ndarray:
    """Change (n, nv) of every generalised force of the perch set-up (ground-kind model,
    root held at ``contact_pose``) due to wing aerodynamics: minus J^T f, i.e. RNEA with the
    aerodynamic external forces minus RNEA without (exact: RNEA is linear in the external
    forces, so the difference is taken at zero velocity and acceleration, with the forces of
    each sample's own velocity).  Columns: the root's (x, y, pitch), then the joints in
    ``bird.joint_names`` order; the root's are :func:`aero_support_wrench`."""
    if bird.kind != "ground":
        raise InputError("support reactions need the ground model (planar root); "
                         "load it with load_bird(..., 'ground')", field="kind", value=bird.kind)
    model, data = bird.model, bird.data
    cols = bird.columns_of(trajectory.joint_names, source)
    qj = np.asarray(trajectory.q, dtype=float)[:, cols]
    vj = np.asarray(trajectory.v, dtype=float)[:, cols]
    n = qj.shape[0]
    q = np.zeros(model.nq)
    v = np.zeros(model.nv)
    zero = np.zeros(model.nv)
    q[:3] = contact_pose
    out = np.zeros((n, model.nv))
    if _layout(bird, params).n_strips == 0:
        return out
    for i in range(n):
        q[3:] = qj[i]
        v[3:] = vj[i]
        fext = aero_external_forces(bird, q, v, params)
        out[i] = pin.rnea(model, data, q, zero, zero, fext) - pin.rnea(model, data, q, zero, zero)
    return out


def aero_support_wrench(bird: BirdModel, trajectory, params: WingAeroParams, *,
                        contact_pose=(0.0, 0.0, 0.0), source: str = "trajectory"
                        ) -> np.ndarray:
    """Change of the perch (support) reaction due to wing aerodynamics, (n, 3):
    (F_x [N], F_y [N], M_z [N m] about the contact, positive nose-up) per sample.

    Same set-up as :func:`avianid.dynamics.inverse.support_reactions` (ground-kind model, root held
    still at ``contact_pose``), so ``support_reactions(...).force_world + out[:, :2]`` and
    ``.moment_contact + out[:, 2]`` are the reactions with aerodynamics.  Exact, because
    RNEA is linear in the external forces: the support must supply minus the aerodynamic
    force and minus its moment about the contact (the root origin).
    """
    return aero_generalised_forces(bird, trajectory, params, contact_pose=contact_pose,
                                   source=source)[:, :3]
