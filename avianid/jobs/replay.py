"""What a replay shows: the bird's configurations and the stability overlays, frame by frame.

:class:`ReplayData` is the one input of the meshcat replay (:mod:`avianid.viz.scene` draws
it, :mod:`avianid.viz.server` serves it live); it is a job output, written into and read
back from a result directory (:mod:`avianid.jobs.result_dir`).  It holds plain arrays in the world frame of
:mod:`avianid.conventions` (x forward, y up; angles anticlockwise from +x), so any result
-- perch inverse dynamics, a ground simulation -- can be replayed once it is turned into
one.  :func:`replay_from_reactions` does that for support reactions (perch results).

Stability windows are stored as the two edge angles of each sector, measured like the
angles of :class:`avianid.stability.StabilityWindows`: the direction from the ground up
through the CoG G, in (0, pi).  The sector is drawn with its apex at G, pointing down
along those directions reversed, i.e. it contains the lines from G through the foot
region; when both edges coincide (a single contact) it is a line.

Nothing here imports meshcat: the data can be built and checked without a viewer.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .. import stability
from .._checks import finite
from ..conventions import FRAME_FRONT_TOE, FRAME_REAR_TOE, G
from ..errors import InputError
from ..model.bird import BirdModel

# Tolerance on the CoM recomputed from the configuration vs the reactions' CoM [m, relative
# to the leg length]: catches a contact pose or joint mapping that differs from the one
# the reactions were computed with.
_COM_MATCH_REL = 1e-6
SUPPORTS = ("ground", "perch")
"""What a replayed bird stands on."""
DEFAULT_PERCH_DIAMETER_M = 0.012
"""Perch diameter drawn when the trial does not give ``perch_diameter_m`` [m] (a 12 mm
dowel, the size of a small bird's perch)."""


def _array(value, field: str, shape: tuple, *, allow_nan: bool) -> np.ndarray:
    arr = np.array(value, dtype=float)  # a copy: the replay must not change under the caller
    if arr.shape != shape:
        raise InputError(f"shape {arr.shape}, expected {shape}", field=field)
    bad = np.isinf(arr) if allow_nan else ~np.isfinite(arr)
    if np.any(bad):
        what = "infinite values" if allow_nan else "NaN or infinite values"
        raise InputError(f"contains {what}", field=field)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class ReplayData:
    """Everything a meshcat replay draws, for n frames (world frame, SI units).

    bird: the model the configurations belong to (perch or ground kind).
    t: (n,) [s], non-decreasing.
    q: (n, nq) full configuration of ``bird.model`` (for the ground model q[:3] is the
        planar root x, y [m], pitch [rad]).
    com_world: (n, 2) whole-body CoM G [m]; the CoM path is drawn through it.
    acceleration_world: (n, 2) net acceleration R_P / m = a_G - g [m/s^2], drawn from G
        (black arrow); NaN rows are not drawn.
    cop_world: (n, 2) centre of pressure on the ground [m] (green triangle); NaN where it
        is undefined (normal force below the threshold) -- nothing is drawn then.
    window_zero_torque_rad: (n, 2) rear and front edge angles [rad] of the zero-torque
        stability window (green sector); NaN rows are not drawn.
    window_torque_rad: (n, 2) the same for the torque-shifted window (yellow sector).
    contact_points_world: (n, nc, 2) [m] points where ground forces act; nc may be 0.
    contact_forces_world: (n, nc, 2) [N] force on the bird at each point (arrows); NaN
        entries are not drawn.
    ground_y_m: height of the ground line (the perch top) [m].
    label: a title for viewers (the HTML page title).
    support: what the bird stands on, ``"ground"`` (a ground plane is drawn) or
        ``"perch"`` (a perch cylinder whose top is the ground line under the contact).
    perch_diameter_m: the perch's diameter [m]; None: :data:`DEFAULT_PERCH_DIAMETER_M`
        (the legend says so).
    toe_off_time_s: T of the time readout's t/T [s]; None: the last time ``t[-1]``.
    """

    bird: BirdModel
    t: np.ndarray
    q: np.ndarray
    com_world: np.ndarray
    acceleration_world: np.ndarray
    cop_world: np.ndarray
    window_zero_torque_rad: np.ndarray
    window_torque_rad: np.ndarray
    contact_points_world: np.ndarray | None = None
    contact_forces_world: np.ndarray | None = None
    ground_y_m: float = 0.0
    label: str = "avianid replay"
    support: str = "ground"
    perch_diameter_m: float | None = None
    toe_off_time_s: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.bird, BirdModel):
            raise InputError(f"expected a BirdModel, got {type(self.bird).__name__}",
                             field="bird")
        t = np.array(self.t, dtype=float)
        if t.ndim != 1 or t.size == 0:
            raise InputError(f"must be a non-empty (n,) array, got shape {t.shape}", field="t")
        if not np.all(np.isfinite(t)) or np.any(np.diff(t) < 0.0):
            raise InputError("must be finite and non-decreasing", field="t")
        t.setflags(write=False)
        n = t.size
        set_ = object.__setattr__
        set_(self, "t", t)
        set_(self, "q", _array(self.q, "q", (n, self.bird.model.nq), allow_nan=False))
        set_(self, "com_world", _array(self.com_world, "com_world", (n, 2), allow_nan=False))
        for name in ("acceleration_world", "cop_world", "window_zero_torque_rad",
                     "window_torque_rad"):
            set_(self, name, _array(getattr(self, name), name, (n, 2), allow_nan=True))
        points, forces = self.contact_points_world, self.contact_forces_world
        if (points is None) != (forces is None):
            raise InputError("give both contact_points_world and contact_forces_world, or "
                             "neither", field="contact_forces_world")
        if points is None:
            points = forces = np.zeros((n, 0, 2))
        points = np.asarray(points, dtype=float)
        if points.ndim != 3 or points.shape[0] != n or points.shape[2] != 2:
            raise InputError(f"shape {points.shape}, expected (n, nc, 2) with n = {n}",
                             field="contact_points_world")
        shape = points.shape
        set_(self, "contact_points_world",
             _array(points, "contact_points_world", shape, allow_nan=True))
        set_(self, "contact_forces_world",
             _array(forces, "contact_forces_world", shape, allow_nan=True))
        set_(self, "ground_y_m", finite(self.ground_y_m, "ground_y_m"))
        if self.support not in SUPPORTS:
            raise InputError(f"expected one of {', '.join(SUPPORTS)}", field="support",
                             value=self.support)
        for name in ("perch_diameter_m", "toe_off_time_s"):
            value = getattr(self, name)
            if value is not None and not (np.isfinite(value) and value > 0):
                raise InputError("must be positive (or None)", field=name, value=value)

    @property
    def duration_s(self) -> float:
        """T of t/T: ``toe_off_time_s``, else the last time (at least 1e-12 s)."""
        return float(self.toe_off_time_s or max(self.t[-1], 1e-12))

    @property
    def n_frames(self) -> int:
        return int(self.t.size)

    @property
    def n_contacts(self) -> int:
        return int(self.contact_points_world.shape[1])


def _model_com(bird: BirdModel, q: np.ndarray) -> np.ndarray:
    out = np.empty((q.shape[0], 2))
    for i, qi in enumerate(q):
        out[i] = pin.centerOfMass(bird.model, bird.data, qi, False)[:2]
    return out


def replay_from_reactions(bird: BirdModel, trajectory, reactions, windows=None, *,
                          root_pitch_rad: float = 0.0, grip: bool = True,
                          label: str = "avianid replay",
                          source: str = "trajectory", perch_diameter_m: float | None = None,
                          toe_off_time_s: float | None = None) -> ReplayData:
    """A replay of support reactions (a perch result, :func:`avianid.dynamics.inverse.support_reactions`).

    ``bird``: the model to draw -- the perch kind (foot welded at the world origin) or the
    ground kind, whose root is then held at the reactions' contact point with pitch
    ``root_pitch_rad`` (the contact pose the reactions were computed with).
    ``trajectory``: anything with ``t`` (n,), ``q`` (n, k) and ``joint_names`` (k,);
    columns are matched to the model's joints by name (extra columns are ignored).
    ``reactions``: :class:`avianid.dynamics.inverse.Reactions` on the same time samples.
    ``windows``: a :class:`avianid.stability.StabilityWindows`, or None to compute them:

    * ``grip=True`` (the prehensile perch, paper fig. 8b): the CoP is drawn at the single
      contact; the windows are lines -- zero-torque from the contact through G, and
      torque-shifted with the torque that puts the CoP at the contact
      (:func:`avianid.stability.torque_for_cop`), which is the acceleration direction;
    * ``grip=False`` (a flat foot resting on the ground): CoP from eq. 4 with
      T_B = dL_G/dt, windows over the foot from the rear to the front toe.

    Either way the CoP and the torque-shifted window are undefined (NaN) where the normal
    force is below 1e-3 of body weight.  The support force is drawn at the contact.
    ``grip=True`` replays stand on a perch (``perch_diameter_m``), ``grip=False`` on the
    ground; ``toe_off_time_s`` is the T of the viewer's t/T.
    """
    t = np.asarray(trajectory.t, dtype=float)
    n = t.size
    r_t = np.asarray(reactions.t, dtype=float)
    if r_t.shape != t.shape or not np.allclose(r_t, t, rtol=0.0, atol=1e-12 + 1e-9 * np.ptp(t)):
        raise InputError("the reactions are not on the trajectory's time samples",
                         field="reactions.t")
    contact = np.asarray(reactions.contact_point_world, dtype=float)
    cols = bird.columns_of(trajectory.joint_names, source)
    q = np.zeros((n, bird.model.nq))
    if bird.n_root:
        q[:, :3] = (contact[0], contact[1], root_pitch_rad)
    elif np.any(contact != 0.0) or root_pitch_rad != 0.0:
        raise InputError("the perch model has its foot at the world origin; these reactions "
                         f"are about {contact.tolist()} with pitch {root_pitch_rad} -- replay "
                         "them on the ground model (load_bird(..., 'ground'))",
                         field="bird", value=bird.kind)
    q[:, bird.n_root:] = np.asarray(trajectory.q, dtype=float)[:, cols]

    com = np.asarray(reactions.com_position_world, dtype=float)
    scale = bird.morphology.leg_length_max_m if bird.morphology is not None else 1.0
    mismatch = np.max(np.abs(_model_com(bird, q) - com))
    if mismatch > _COM_MATCH_REL * scale:
        raise InputError(f"the model's CoM differs from the reactions' by {mismatch:.3g} m: "
                         "they were computed with another model, joint mapping or contact "
                         "pose (root_pitch_rad?)", field="reactions", value=mismatch)

    mass = float(reactions.mass_kg)
    weight = mass * G
    acc_net = np.asarray(reactions.com_acceleration_world, dtype=float) + np.array([0.0, G])
    reaction = stability.net_ground_reaction(mass, reactions.com_acceleration_world)
    threshold = stability.normal_force_threshold(body_weight_n=weight)
    y_ground = float(contact[1])
    if grip:
        torque = stability.torque_for_cop(com, reaction, contact[0], y_ground=y_ground)
        rear_x = front_x = contact[0]
        cop_x = np.where(reaction[:, 1] >= threshold, contact[0], np.nan)
    else:
        if not bird.n_root:
            raise InputError("grip=False needs the toe positions of a ground model",
                             field="grip")
        torque = np.asarray(reactions.angular_momentum_rate, dtype=float)
        pin.framesForwardKinematics(bird.model, bird.data, q[0])
        rear_x = float(bird.data.oMf[bird.frames[FRAME_REAR_TOE]].translation[0])
        front_x = float(bird.data.oMf[bird.frames[FRAME_FRONT_TOE]].translation[0])
        cop_x = stability.center_of_pressure(com, reaction, torque, y_ground=y_ground,
                                             body_weight_n=weight)
    if windows is None:
        windows = stability.stability_windows(com, reaction, torque, rear_x, front_x,
                                              y_ground=y_ground, body_weight_n=weight)
    zero = np.column_stack([windows.zero_torque_rear_edge_rad,
                            windows.zero_torque_front_edge_rad])
    shifted = np.column_stack([windows.rear_edge_rad, windows.front_edge_rad])
    if zero.shape != (n, 2):
        raise InputError(f"{zero.shape[0]} samples, expected {n}", field="windows")
    cop = np.column_stack([cop_x, np.where(np.isnan(cop_x), np.nan, y_ground)])
    force = np.asarray(reactions.force_world, dtype=float)
    return ReplayData(bird=bird, t=t, q=q, com_world=com, acceleration_world=acc_net,
                      cop_world=cop, window_zero_torque_rad=zero, window_torque_rad=shifted,
                      contact_points_world=np.broadcast_to(contact, (n, 1, 2)),
                      contact_forces_world=force[:, None, :], ground_y_m=y_ground, label=label,
                      support="perch" if grip else "ground", perch_diameter_m=perch_diameter_m,
                      toe_off_time_s=toe_off_time_s)


def replay_from_simulation(bird: BirdModel, result, windows=None, *,
                           label: str = "avianid replay",
                           toe_off_time_s: float | None = None) -> ReplayData:
    """A replay of a ground simulation (:class:`avianid.simulate.SimulationResult`).

    ``bird``: the simulated ground model.  ``windows``: per-sample
    :class:`avianid.stability.StabilityWindows` (default
    :func:`avianid.jobs.ground.simulation_windows`: the loaded toes' window).  Per-toe ground
    forces are drawn at the toes; nothing for a toe carrying no load.  ``toe_off_time_s``:
    the T of the viewer's t/T (the experimental toe-off time; None: the last time).
    """
    from .ground import simulation_windows

    if result.q.shape[1] != bird.model.nq:
        raise InputError(f"the result has {result.q.shape[1]} coordinates, the model "
                         f"{bird.model.nq}: pass the simulated model", field="bird")
    if windows is None:
        windows = simulation_windows(result)
    f = np.array(result.contact_force, dtype=float)
    f[f[:, :, 1] <= 0.0] = np.nan
    # the ground reaction per unit mass: a_G - g of the paper, and still the vector the
    # stability windows and the CoP refer to when external (e.g. aerodynamic) forces act
    acc = np.asarray(result.grf, dtype=float) / result.total_mass_kg
    cop = np.column_stack([result.cop_x, np.where(np.isnan(result.cop_x), np.nan, 0.0)])
    return ReplayData(
        bird=bird, t=result.t, q=result.q, com_world=result.com_position,
        acceleration_world=acc, cop_world=cop,
        window_zero_torque_rad=np.column_stack([windows.zero_torque_rear_edge_rad,
                                                windows.zero_torque_front_edge_rad]),
        window_torque_rad=np.column_stack([windows.rear_edge_rad, windows.front_edge_rad]),
        contact_points_world=result.contact_position, contact_forces_world=f, label=label,
        toe_off_time_s=toe_off_time_s)


_PAIRS = (("com_world", "com"), ("acceleration_world", "net_acc"), ("cop_world", "cop"),
          ("window_zero_torque_rad", "window_zero_torque"), ("window_torque_rad", "window"))


def replay_columns(replay: ReplayData) -> dict[str, np.ndarray]:
    """Flat CSV columns holding everything a replay draws (inverse of
    :func:`replay_from_columns`): ``replay_t``, ``q_<coordinate>``, ``com_x``/``_y``,
    ``net_acc_x``/``_y`` [m/s^2], ``cop_x``/``_y``, ``window[_zero_torque]_rear``/``_front``
    [rad], ``contact<k>_x``/``_y`` and ``contact<k>_fx``/``_fy`` [N]."""
    names = _coordinate_names(replay.bird)
    cols = {"replay_t": replay.t}
    for j, name in enumerate(names):
        cols[f"q_{name}"] = replay.q[:, j]
    for attr, stem in _PAIRS:
        a = getattr(replay, attr)
        sfx = ("rear", "front") if attr.startswith("window") else ("x", "y")
        cols[f"{stem}_{sfx[0]}"], cols[f"{stem}_{sfx[1]}"] = a[:, 0], a[:, 1]
    for k in range(replay.n_contacts):
        p, f = replay.contact_points_world[:, k], replay.contact_forces_world[:, k]
        cols[f"contact{k}_x"], cols[f"contact{k}_y"] = p[:, 0], p[:, 1]
        cols[f"contact{k}_fx"], cols[f"contact{k}_fy"] = f[:, 0], f[:, 1]
    return cols


def replay_from_columns(bird: BirdModel, columns: dict[str, np.ndarray], *,
                        ground_y_m: float = 0.0, label: str = "avianid replay",
                        source: str = "columns", support: str = "ground",
                        perch_diameter_m: float | None = None,
                        toe_off_time_s: float | None = None) -> ReplayData:
    """Rebuild a replay from :func:`replay_columns` output (e.g. a result CSV); the
    columns do not say what the bird stood on: pass ``support`` (and the perch diameter)."""
    def col(name):
        if name not in columns:
            raise InputError(f"missing column; is this an avianid result? It has "
                             f"{', '.join(sorted(columns)[:12])}...", source=source, field=name)
        return np.asarray(columns[name], dtype=float)

    q = np.column_stack([col(f"q_{n}") for n in _coordinate_names(bird)])
    kw = {}
    for attr, stem in _PAIRS:
        sfx = ("rear", "front") if attr.startswith("window") else ("x", "y")
        kw[attr] = np.column_stack([col(f"{stem}_{sfx[0]}"), col(f"{stem}_{sfx[1]}")])
    nc = sum(1 for k in columns if k.startswith("contact") and k.endswith("_fx"))
    pts = np.stack([np.column_stack([col(f"contact{k}_x"), col(f"contact{k}_y")])
                    for k in range(nc)], axis=1) if nc else None
    frc = np.stack([np.column_stack([col(f"contact{k}_fx"), col(f"contact{k}_fy")])
                    for k in range(nc)], axis=1) if nc else None
    return ReplayData(bird=bird, t=col("replay_t"), q=q, contact_points_world=pts,
                      contact_forces_world=frc, ground_y_m=ground_y_m, label=label,
                      support=support, perch_diameter_m=perch_diameter_m,
                      toe_off_time_s=toe_off_time_s, **kw)


def _coordinate_names(bird: BirdModel) -> tuple[str, ...]:
    root = ("root_x", "root_y", "root_pitch") if bird.n_root else ()
    return root + tuple(bird.joint_names)
