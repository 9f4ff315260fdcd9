"""The 15-DOF tractor semi-trailer ride model (MODEL.md), batch-first.

The model is assembled from a list of named elements, each a spring-damper pair
(k, c) acting on a deflection Δ = gᵀX (positive = compression):
K = Σ k g gᵀ, C = Σ c g gᵀ, plus the frame bending terms. Every array has a
leading batch axis: a batch of configurations (a parameter sweep) is assembled
in one call, and a single vehicle is a batch of one.

Pipeline: :func:`resolve` turns a :class:`~ride_env.config.VehicleConfig` into a
flat dict of physical scalars (options resolved, tire law applied, geometry
derived, beam integrals computed once); :func:`assemble` turns a stack of such
dicts into a :class:`VehicleModel` with M, C, K, the road-input matrices, the
element table and the output table.

Sign conventions: heave positive down, pitch positive nose up; a point a distance
s ahead of a body's CG moves down by z − sθ.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np

from ride_env.beam import BeamMode, beam_mode
from ride_env.config import VehicleConfig, load_tire_catalogue

__all__ = [
    "COORDINATES",
    "ELEMENTS",
    "GRAVITY_M_S2",
    "N_AXLES",
    "N_DOF",
    "Coordinate",
    "Element",
    "OutputSpec",
    "VehicleModel",
    "assemble",
    "build_model",
    "derive_geometry",
    "resolve",
]

GRAVITY_M_S2 = 9.80665
N_DOF = 15
N_AXLES = 5


@dataclass(frozen=True)
class Coordinate:
    """One generalised coordinate: index, name, meaning and unit."""

    index: int
    name: str
    meaning: str
    unit: str


COORDINATES: tuple[Coordinate, ...] = tuple(
    Coordinate(i, n, m, u) for i, (n, m, u) in enumerate([
        ("zs", "driver seat heave", "m"),
        ("zc", "cab CG heave", "m"),
        ("thc", "cab pitch", "rad"),
        ("ze", "engine heave", "m"),
        ("zt", "tractor frame CG heave", "m"),
        ("tht", "tractor frame pitch", "rad"),
        ("qt", "tractor frame beaming (modal coordinate, C=1 shape)", "m"),
        ("ztlr", "trailer CG heave", "m"),
        ("thtlr", "trailer pitch", "rad"),
        ("qtlr", "trailer frame beaming (modal coordinate, C=1 shape)", "m"),
        ("z1", "axle 1 (steer) heave", "m"),
        ("z2", "axle 2 (drive 1) heave", "m"),
        ("z3", "axle 3 (drive 2) heave", "m"),
        ("z4", "axle 4 (trailer 1) heave", "m"),
        ("z5", "axle 5 (trailer 2) heave", "m"),
    ])
)
IDX = {c.name: c.index for c in COORDINATES}

#: Element names in assembly order; tires are ``tire1`` .. ``tire5``.
ELEMENTS: tuple[str, ...] = (
    "seat", "cab_front", "cab_rear", "engine", "fifth_wheel",
    "axle1", "axle2", "axle3", "axle4", "axle5",
    "tire1", "tire2", "tire3", "tire4", "tire5",
)


# --------------------------------------------------------------------------- resolve


def derive_geometry(cfg: VehicleConfig) -> dict[str, float]:
    """MODEL.md's geometry symbols from the thesis's stations (one place, tested).

    Tractor distances from the tractor CG: a (axle 1, ahead), b (axle 2, behind),
    d (axle 3, behind), i (fifth wheel, behind), l (cab front mount, ahead),
    j (cab rear mount, behind), m (engine, ahead). Cab distances from the cab CG:
    n (front mount, ahead), p (rear mount, behind), r (seat, ahead). Trailer from
    its CG: e (fifth wheel, ahead), f (axle 4, behind), h (axle 5, behind).
    Negative values mean the other side (e.g. j < 0: the rear mount is ahead of
    the tractor CG). All in metres.
    """
    g = cfg.geometry
    a1 = g.a1_m.value
    e = (g.trailer_cg_loaded_m if cfg.options.trailer_load == "loaded"
         else g.trailer_cg_unloaded_m).value
    return {
        "a": a1 - g.b_a1_m.value,
        "b": g.b_a2_m.value - a1,
        "d": g.b_a3_m.value - a1,
        "i": g.b_fw_m.value - a1,
        "l": a1 - g.b_cf_m.value,
        "j": g.b_cr_m.value - a1,
        "m": a1 - g.b_e_m.value,
        "n": g.b_cab_cg_m.value - g.b_cf_m.value,
        "p": g.b_cr_m.value - g.b_cab_cg_m.value,
        "r": g.b_cab_cg_m.value - g.b_seat_m.value,
        "h1": g.h1_m.value,
        "e": e,
        "f": g.b_a4_m.value - e,
        "h": g.b_a5_m.value - e,
    }


@lru_cache(maxsize=4096)
def _beam_terms(beam: BeamMode, a_cg: float, points: tuple[tuple[str, float], ...]
                ) -> tuple[dict[str, float], dict[str, float]]:
    """Span integrals and mode-shape values at the connection points (cached: sweeps
    that keep the geometry reuse them)."""
    return beam.integrals(a_cg), {k: float(beam.shape(x)) for k, x in points}


def resolve(cfg: VehicleConfig) -> dict[str, float]:
    """Flat physical parameters of one configuration (SI units, per axle).

    Applies the discrete options (which elements are rigid, which trailer mass,
    which beam supports), the tire stiffness law, the geometry derivation and the
    frame integrals. The keys are what :func:`assemble` reads.
    """
    o, s, cm, ms = cfg.options, cfg.suspension, cfg.cab_mounts, cfg.mass
    k_rigid = cfg.rigid.k_N_per_m.value
    geo = derive_geometry(cfg)
    p: dict[str, float] = {f"geo_{k}": v for k, v in geo.items()}

    # masses
    loaded = o.trailer_load == "loaded"
    p.update({
        "m_s": ms.seat_kg.value, "m_c": ms.cab_kg.value, "I_c": ms.cab_pitch_inertia_kg_m2.value,
        "m_e": ms.engine_kg.value, "m_t": ms.tractor_frame_kg.value,
        "I_t": ms.tractor_frame_pitch_inertia_kg_m2.value,
        "m_tlr": (ms.trailer_loaded_kg if loaded else ms.trailer_unloaded_kg).value,
        "I_tlr": (ms.trailer_loaded_pitch_inertia_kg_m2 if loaded
                  else ms.trailer_unloaded_pitch_inertia_kg_m2).value,
    })
    for n in range(1, 6):
        p[f"m_{n}"] = getattr(ms, f"axle{n}_kg").value

    # seat, cab mounts, engine, fifth wheel
    p["k_seat"], p["c_seat"] = ((s.seat_k_N_per_m.value, s.seat_c_N_s_per_m.value)
                                if o.seat_suspension else (k_rigid, 0.0))
    rc = cm.rigid_c_N_s_per_m.value
    front_susp = o.cab_suspension in ("front", "full")
    rear_susp = o.cab_suspension in ("rear", "full")
    full = o.cab_suspension == "full"
    p["k_cab_front"] = ((cm.full_front_k_N_per_m if full else cm.front_k_N_per_m).value
                        if front_susp else k_rigid)
    p["k_cab_rear"] = ((cm.full_rear_k_N_per_m if full else cm.rear_k_N_per_m).value
                       if rear_susp else k_rigid)
    p["c_cab_front"] = {"front": cm.front_only_front_c_N_s_per_m.value,
                        "full": cm.full_front_c_N_s_per_m.value}.get(o.cab_suspension, rc)
    p["c_cab_rear"] = {"rear": cm.rear_only_rear_c_N_s_per_m.value,
                       "full": cm.full_rear_c_N_s_per_m.value}.get(o.cab_suspension, rc)
    p["k_engine"], p["c_engine"] = s.engine_k_N_per_m.value, s.engine_c_N_s_per_m.value
    fw_susp = o.fifth_wheel == "suspension"
    p["k_fifth_wheel"] = s.fifth_wheel_k_N_per_m.value if fw_susp else k_rigid
    p["c_fifth_wheel"] = s.fifth_wheel_c_N_s_per_m.value if fw_susp else 0.0
    # 1.0: a conventional fifth wheel (a rigid joint, its "stroke" is the penalty spring's)
    p["fifth_wheel_rigid"] = 0.0 if fw_susp else 1.0
    for n in range(1, 6):
        p[f"k_axle{n}"] = getattr(s, f"axle{n}_k_N_per_m").value
        p[f"c_axle{n}"] = getattr(s, f"axle{n}_c_N_s_per_m").value

    # tires (per axle = per tire x tires per axle)
    cat = load_tire_catalogue()
    t = cfg.tires
    groups = {1: "steer", 2: "drive", 3: "drive", 4: "trailer", 5: "trailer"}
    for n, grp in groups.items():
        spec = getattr(t, grp)
        tt = cat.tires[spec.type]
        p[f"k_tire{n}"] = (spec.per_axle * tt.stiffness_N_per_m(spec.pressure_psi)
                           * getattr(t, f"{grp}_k_scale").value)
        p[f"c_tire{n}"] = (spec.per_axle * tt.c_N_s_per_m.value
                           * getattr(t, f"{grp}_c_scale").value)

    # positions along the frames (m): tractor from axle 1, trailer from the fifth wheel
    g = cfg.geometry
    b1 = g.b_a1_m.value
    xt = {"cab_front": g.b_cf_m.value - b1, "cab_rear": g.b_cr_m.value - b1,
          "engine": g.b_e_m.value - b1, "fifth_wheel": g.b_fw_m.value - b1,
          "axle1": 0.0, "axle2": g.b_a2_m.value - b1, "axle3": g.b_a3_m.value - b1}
    xl = {"fifth_wheel": 0.0, "axle4": g.b_a4_m.value, "axle5": g.b_a5_m.value}
    for k, v in xt.items():
        p[f"xt_{k}"] = v
    for k, v in xl.items():
        p[f"xl_{k}"] = v
    # axle distances behind axle 1 (road delays)
    p["dist_1"] = 0.0
    p["dist_2"], p["dist_3"] = xt["axle2"], xt["axle3"]
    p["dist_4"] = xt["fifth_wheel"] + xl["axle4"]
    p["dist_5"] = xt["fifth_wheel"] + xl["axle5"]

    # frames: uniform mass per length over the span, so ∫ρA dx equals the body mass
    span_t = xt["axle3"]
    span_l = xl["axle5"]
    if fw_susp:
        bt = beam_mode("free_free", span_t, span_t)
        bl_ = beam_mode("free_free", span_l, span_l)
    else:
        bt = beam_mode("free_pinned", xt["fifth_wheel"], span_t)
        bl_ = beam_mode("pinned_free", span_l, span_l)
    zeta = cfg.frames.frame_damping_ratio.value
    nm = cfg.frames.n_modes
    p["n_modes"] = float(nm)
    for tag, beam, mass, a_cg, fb, xs in (
        ("t", bt, p["m_t"], geo["a"], cfg.frames.tractor_beaming_hz.value, xt),
        ("l", bl_, p["m_tlr"], geo["e"], cfg.frames.trailer_beaming_hz.value, xl),
    ):
        if nm > 1:
            _higher_modes(p, tag, beam, mass / beam.span_m, a_cg, fb, zeta, nm, xs)
        rho = mass / beam.span_m
        ints, shapes = _beam_terms(beam, a_cg, tuple(xs.items()))
        p[f"rhoA_{tag}"] = rho
        p[f"beam_{tag}_MzT"] = -rho * ints["arm"]
        p[f"beam_{tag}_Mzq"] = rho * ints["X"]
        p[f"beam_{tag}_MTq"] = -rho * ints["armX"]
        p[f"beam_{tag}_Mqq"] = rho * ints["X2"]
        w = 2.0 * np.pi * fb
        # Modal stiffness: the bare-frame mode frequency on the physical span is f_b,
        # k_q = (2π f_b)² ∫ρA X² dx (equal to ∫EI X''² dx when span = l, see docs).
        p[f"beam_{tag}_Kqq"] = w**2 * p[f"beam_{tag}_Mqq"]
        p[f"beam_{tag}_EI"] = w**2 * rho * beam.l_m**4 / beam.beta_l**4
        p[f"beam_{tag}_Cqq"] = 2.0 * zeta * w * p[f"beam_{tag}_Mqq"]
        p[f"beam_{tag}_a"] = a_cg
        for k, v in shapes.items():
            p[f"f{tag}_{k}"] = v
    p["speed_m_s"] = cfg.operating.speed_m_s.value
    return p


def _higher_modes(p: dict[str, float], tag: str, first: BeamMode, rho: float, a_cg: float,
                  fb: float, zeta: float, nm: int, xs: Mapping[str, float]) -> None:
    """Terms of bending modes 2 … ``nm`` of one frame (``frames.n_modes`` > 1).

    Mode k has the shape of the same support case at the k-th root βₖl and, with EI
    fixed by the first mode's frequency f_b, the bare-frame frequency
    fₖ = f_b (βₖl / β₁l)². Keys: ``beam_{tag}{k}_Mzq``, ``_MTq`` (coupling to heave and
    pitch), ``_M{j}q`` (to mode j < k; 0 on the span when span = l, by orthogonality),
    ``_f_hz``, and the shape values ``f{tag}{k}_{point}``. The modal stiffness and damping
    matrices are K = Ω M_qq Ω and C = ζ (Ω M_qq + M_qq Ω) over the modal block
    (Ω = diag 2π fₖ): for mode 1 alone they are round 1's (2π f_b)² M_qq and
    2ζ (2π f_b) M_qq; for orthogonal modes they are diagonal.
    """
    modes = [first] + [beam_mode(first.support, first.l_m, first.span_m, k)
                       for k in range(2, nm + 1)]
    p[f"beam_{tag}1_f_hz"] = fb
    for k, bm in enumerate(modes[1:], start=2):
        ints, shapes = _beam_terms(bm, a_cg, tuple(xs.items()))
        p[f"beam_{tag}{k}_Mzq"] = rho * ints["X"]
        p[f"beam_{tag}{k}_MTq"] = -rho * ints["armX"]
        p[f"beam_{tag}{k}_Mqq"] = rho * ints["X2"]
        p[f"beam_{tag}{k}_f_hz"] = fb * (bm.beta_l / first.beta_l) ** 2
        for j in range(1, k):
            p[f"beam_{tag}{k}_M{j}q"] = rho * _cross(bm, modes[j - 1])
        for name, v in shapes.items():
            p[f"f{tag}{k}_{name}"] = v
    p[f"beam_{tag}_zeta"] = zeta


@lru_cache(maxsize=1024)
def _cross(a: BeamMode, b: BeamMode) -> float:
    return a.cross(b)


def coordinate_names(n_modes: int = 1) -> tuple[str, ...]:
    """Names of the coordinates of a model with ``n_modes`` bending modes per frame: the 15
    of :data:`COORDINATES`, then ``qt2`` … ``qt{n}``, then ``qtlr2`` … ``qtlr{n}``."""
    extra = [f"qt{k}" for k in range(2, n_modes + 1)] + [f"qtlr{k}" for k in range(2, n_modes + 1)]
    return tuple(c.name for c in COORDINATES) + tuple(extra)


def _mode_index(tag: str, k: int, nm: int) -> int:
    """Coordinate index of bending mode k of frame ``tag`` ("t" or "l")."""
    if k == 1:
        return IDX["qt"] if tag == "t" else IDX["qtlr"]
    return N_DOF + (k - 2) + (0 if tag == "t" else nm - 1)


# --------------------------------------------------------------------------- assemble


@dataclass(frozen=True)
class Element:
    """A named spring-damper on deflection Δ = g·X (+ road term for tires).

    Arrays have a leading batch axis: ``k`` and ``c`` (n_batch,), ``g`` (n_batch, 15).
    For tire n the deflection is z_n − z_rn: ``road_index`` = n − 1.
    """

    name: str
    k_N_per_m: np.ndarray
    c_N_s_per_m: np.ndarray
    g: np.ndarray
    road_index: int | None = None


@dataclass(frozen=True)
class OutputSpec:
    """y = Cx X + Cv Ẋ + Ca Ẍ + Du U + Dv U̇ for one named output (batched rows)."""

    name: str
    unit: str
    meaning: str
    cx: np.ndarray
    cv: np.ndarray
    ca: np.ndarray
    du: np.ndarray
    dv: np.ndarray


def _stack(params: Mapping[str, Any] | Sequence[Mapping[str, float]]) -> dict[str, np.ndarray]:
    if isinstance(params, Mapping):
        out = {k: np.atleast_1d(np.asarray(v, dtype=float)) for k, v in params.items()}
        n = max(v.shape[0] for v in out.values())
        return {k: np.broadcast_to(v, (n,)).copy() for k, v in out.items()}
    keys = params[0].keys()
    return {k: np.array([q[k] for q in params], dtype=float) for k in keys}


@dataclass(frozen=True)
class VehicleModel:
    """Batched linear model  M Ẍ + C Ẋ + K X = A_r U̇ + B_r U,  U = road under axles 1..5.

    Attributes:
        M, C, K: (n_batch, 15, 15) mass (kg, kg m²), damping, stiffness matrices.
        Ar, Br: (n_batch, 15, 5) road-rate and road-displacement input matrices.
        gravity_N: (n_batch, 15) generalised gravity load G = g M u (u: unit heave of
            every body).
        axle_distance_m: (n_batch, 5) distance of each axle behind axle 1.
        speed_m_s: (n_batch,) forward speed.
        elements: the named spring-damper elements.
        params: the stacked resolved parameters (n_batch,) each.
        names: configuration names of the batch members.
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    Ar: np.ndarray
    Br: np.ndarray
    gravity_N: np.ndarray
    axle_distance_m: np.ndarray
    speed_m_s: np.ndarray
    elements: dict[str, Element]
    params: dict[str, np.ndarray]
    names: tuple[str, ...] = field(default=())

    @property
    def n_batch(self) -> int:
        """Number of configurations in the batch."""
        return int(self.M.shape[0])

    @property
    def n_dof(self) -> int:
        """Number of coordinates (15, plus 2 (n_modes − 1) with ``frames.n_modes`` > 1)."""
        return int(self.M.shape[1])

    @property
    def n_modes(self) -> int:
        """Bending modes per frame (1 = the thesis)."""
        return (self.n_dof - N_DOF) // 2 + 1

    @property
    def coordinate_names(self) -> tuple[str, ...]:
        """Names of the coordinates, in the order of X."""
        return coordinate_names(self.n_modes)

    @property
    def axle_delay_s(self) -> np.ndarray:
        """(n_batch, 5) time delay of each axle's road input behind axle 1 (s)."""
        return self.axle_distance_m / self.speed_m_s[:, None]

    def outputs(self, names: Sequence[str] | None = None) -> list[OutputSpec]:
        """Output definitions (see :func:`output_table`); all of them when ``names`` is None."""
        table = output_table(self)
        if names is None:
            return list(table.values())
        missing = [n for n in names if n not in table]
        if missing:
            import difflib

            hint = difflib.get_close_matches(missing[0], list(table), n=1)
            raise ValueError(f"unknown output {missing[0]!r}; allowed: {', '.join(table)}"
                             + (f". Did you mean {hint[0]!r}?" if hint else ""))
        return [table[n] for n in names]

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """First-order form ẋ = A x + B_u U + B_du U̇ with x = [X, Ẋ] (30 states).

        Returns A (n_batch, 30, 30), B_u and B_du (n_batch, 30, 5).
        """
        n = self.n_batch
        nd = self.n_dof
        minv = np.linalg.inv(self.M)
        a = np.zeros((n, 2 * nd, 2 * nd))
        a[:, :nd, nd:] = np.eye(nd)
        a[:, nd:, :nd] = -minv @ self.K
        a[:, nd:, nd:] = -minv @ self.C
        bu = np.zeros((n, 2 * nd, N_AXLES))
        bdu = np.zeros((n, 2 * nd, N_AXLES))
        bu[:, nd:] = minv @ self.Br
        bdu[:, nd:] = minv @ self.Ar
        return a, bu, bdu

    def select(self, index: int | slice | np.ndarray) -> VehicleModel:
        """A sub-batch (index keeps the batch axis)."""
        idx = np.atleast_1d(np.arange(self.n_batch)[index])
        els = {k: Element(e.name, e.k_N_per_m[idx], e.c_N_s_per_m[idx], e.g[idx], e.road_index)
               for k, e in self.elements.items()}
        return VehicleModel(
            M=self.M[idx], C=self.C[idx], K=self.K[idx], Ar=self.Ar[idx], Br=self.Br[idx],
            gravity_N=self.gravity_N[idx], axle_distance_m=self.axle_distance_m[idx],
            speed_m_s=self.speed_m_s[idx], elements=els,
            params={k: v[idx] for k, v in self.params.items()},
            names=tuple(self.names[i] for i in idx) if self.names else ())


def _frame_row(n: int, zi: int, ti: int, qi: int, a: np.ndarray, x: np.ndarray,
               f: np.ndarray, nd: int = N_DOF) -> np.ndarray:
    """g-row of a frame point at beam coordinate x: z − (a − x)θ + f q."""
    g = np.zeros((n, nd))
    g[:, zi] = 1.0
    g[:, ti] = -(a - x)
    g[:, qi] = f
    return g


def assemble(params: Mapping[str, Any] | Sequence[Mapping[str, float]],
             names: Sequence[str] = ()) -> VehicleModel:
    """Assemble the batched model from resolved parameters.

    Args:
        params: one dict from :func:`resolve`, a list of them, or a dict of arrays
            (n_batch,) per key (a parameter sweep).
        names: optional labels of the batch members.
    """
    if not isinstance(params, Mapping):
        counts = {int(q.get("n_modes", 1)) for q in params}
        if len(counts) > 1:
            raise ValueError("every configuration of a batch must have the same frames.n_modes, "
                             f"got {sorted(counts)}")
    p = _stack(params)
    n = p["m_s"].shape[0]
    nm = int(p["n_modes"][0]) if "n_modes" in p else 1
    if "n_modes" in p and np.any(p["n_modes"] != nm):
        raise ValueError("every configuration of a batch must have the same frames.n_modes, "
                         f"got {sorted(set(p['n_modes'].astype(int).tolist()))}")
    nd = N_DOF + 2 * (nm - 1)
    zeros = np.zeros((n, nd))

    def unit(*pairs: tuple[str, Any]) -> np.ndarray:
        g = zeros.copy()
        for name, val in pairs:
            g[:, IDX[name]] = val
        return g

    at = p["beam_t_a"]
    al = p["beam_l_a"]

    def tractor(pt: str) -> np.ndarray:
        g = _frame_row(n, IDX["zt"], IDX["tht"], IDX["qt"], at, p[f"xt_{pt}"], p[f"ft_{pt}"],
                       nd)
        for k in range(2, nm + 1):
            g[:, _mode_index("t", k, nm)] = p[f"ft{k}_{pt}"]
        return g

    def trailer(pt: str) -> np.ndarray:
        g = _frame_row(n, IDX["ztlr"], IDX["thtlr"], IDX["qtlr"], al, p[f"xl_{pt}"],
                       p[f"fl_{pt}"], nd)
        for k in range(2, nm + 1):
            g[:, _mode_index("l", k, nm)] = p[f"fl{k}_{pt}"]
        return g

    r, nn, pp = p["geo_r"], p["geo_n"], p["geo_p"]
    gs: dict[str, np.ndarray] = {
        "seat": unit(("zs", 1.0), ("zc", -1.0), ("thc", r)),
        "cab_front": unit(("zc", 1.0), ("thc", -nn)) - tractor("cab_front"),
        "cab_rear": unit(("zc", 1.0), ("thc", pp)) - tractor("cab_rear"),
        "engine": unit(("ze", 1.0)) - tractor("engine"),
        "fifth_wheel": tractor("fifth_wheel") - trailer("fifth_wheel"),
        "axle1": tractor("axle1") - unit(("z1", 1.0)),
        "axle2": tractor("axle2") - unit(("z2", 1.0)),
        "axle3": tractor("axle3") - unit(("z3", 1.0)),
        "axle4": trailer("axle4") - unit(("z4", 1.0)),
        "axle5": trailer("axle5") - unit(("z5", 1.0)),
    }
    for k in range(1, 6):
        gs[f"tire{k}"] = unit((f"z{k}", 1.0))

    elements: dict[str, Element] = {}
    K = np.zeros((n, nd, nd))
    C = np.zeros((n, nd, nd))
    for name in ELEMENTS:
        k, c, g = p[f"k_{name}"], p[f"c_{name}"], gs[name]
        outer = g[:, :, None] * g[:, None, :]
        K += k[:, None, None] * outer
        C += c[:, None, None] * outer
        road = int(name[-1]) - 1 if name.startswith("tire") else None
        elements[name] = Element(name, k, c, g, road)
    if nm == 1:
        for tag, qi in (("t", IDX["qt"]), ("l", IDX["qtlr"])):
            K[:, qi, qi] += p[f"beam_{tag}_Kqq"]
            C[:, qi, qi] += p[f"beam_{tag}_Cqq"]

    M = np.zeros((n, nd, nd))
    for name, key in (("zs", "m_s"), ("zc", "m_c"), ("thc", "I_c"), ("ze", "m_e"),
                      ("zt", "m_t"), ("tht", "I_t"), ("ztlr", "m_tlr"), ("thtlr", "I_tlr"),
                      ("z1", "m_1"), ("z2", "m_2"), ("z3", "m_3"), ("z4", "m_4"),
                      ("z5", "m_5")):
        M[:, IDX[name], IDX[name]] = p[key]
    for tag, (zi, ti, qi) in (("t", ("zt", "tht", "qt")), ("l", ("ztlr", "thtlr", "qtlr"))):
        z, t, q = IDX[zi], IDX[ti], IDX[qi]
        for (i, j), key in (((z, t), "MzT"), ((z, q), "Mzq"), ((t, q), "MTq")):
            M[:, i, j] = M[:, j, i] = p[f"beam_{tag}_{key}"]
        M[:, q, q] = p[f"beam_{tag}_Mqq"]
        for k in range(2, nm + 1):
            qk = _mode_index(tag, k, nm)
            M[:, z, qk] = M[:, qk, z] = p[f"beam_{tag}{k}_Mzq"]
            M[:, t, qk] = M[:, qk, t] = p[f"beam_{tag}{k}_MTq"]
            M[:, qk, qk] = p[f"beam_{tag}{k}_Mqq"]
            for j in range(1, k):
                qj = _mode_index(tag, j, nm)
                M[:, qj, qk] = M[:, qk, qj] = p[f"beam_{tag}{k}_M{j}q"]
    if nm > 1:  # modal block: K = Ω M_qq Ω, C = ζ (Ω M_qq + M_qq Ω) (see _higher_modes)
        for tag in ("t", "l"):
            qs = [_mode_index(tag, k, nm) for k in range(1, nm + 1)]
            mb = M[:, qs][:, :, qs]
            om = 2.0 * np.pi * np.stack([p[f"beam_{tag}{k}_f_hz"] for k in range(1, nm + 1)], 1)
            K[:, np.ix_(qs, qs)[0], np.ix_(qs, qs)[1]] += om[:, :, None] * mb * om[:, None, :]
            C[:, np.ix_(qs, qs)[0], np.ix_(qs, qs)[1]] += (
                p[f"beam_{tag}_zeta"][:, None, None] * (om[:, :, None] + om[:, None, :]) * mb)

    Ar = np.zeros((n, nd, N_AXLES))
    Br = np.zeros((n, nd, N_AXLES))
    for k in range(N_AXLES):
        Ar[:, IDX[f"z{k + 1}"], k] = p[f"c_tire{k + 1}"]
        Br[:, IDX[f"z{k + 1}"], k] = p[f"k_tire{k + 1}"]

    u = np.zeros(nd)
    for name in ("zs", "zc", "ze", "zt", "ztlr", "z1", "z2", "z3", "z4", "z5"):
        u[IDX[name]] = 1.0
    gravity = GRAVITY_M_S2 * (M @ u)

    dist = np.stack([p[f"dist_{k}"] for k in range(1, 6)], axis=1)
    return VehicleModel(M=M, C=C, K=K, Ar=Ar, Br=Br, gravity_N=gravity,
                        axle_distance_m=dist, speed_m_s=p["speed_m_s"], elements=elements,
                        params=p, names=tuple(names))


def build_model(configs: VehicleConfig | Sequence[VehicleConfig]) -> VehicleModel:
    """Resolve and assemble one configuration or a list of them (one batch)."""
    cfgs = [configs] if isinstance(configs, VehicleConfig) else list(configs)
    if not cfgs:
        raise ValueError("build_model needs at least one configuration")
    model = assemble([resolve(c) for c in cfgs], names=[c.name for c in cfgs])
    check_mass_matrix(model, cfgs)
    return model


def check_mass_matrix(model: VehicleModel, cfgs: Sequence[VehicleConfig]) -> None:
    """Raise ConfigError if a mass matrix is not positive definite.

    With the frame coupling terms, M is positive definite only if each frame's pitch
    inertia exceeds what its mass distribution implies; the error names those keys.
    """
    from ride_env.config import ConfigError

    lam_min = np.linalg.eigvalsh(model.M)[:, 0]
    bad = np.flatnonzero(~(lam_min > 0))
    if bad.size:
        c = cfgs[int(bad[0])]
        m = c.mass
        raise ConfigError(
            f"mass matrix of config {c.name!r} is not positive definite (smallest eigenvalue "
            f"{lam_min[bad[0]]:.3g}); check mass.tractor_frame_pitch_inertia_kg_m2 = "
            f"{m.tractor_frame_pitch_inertia_kg_m2.value!r} and the trailer pitch inertias "
            f"against the frames' mass distribution (each must exceed ∫ρA(a − x)² dx)")


# --------------------------------------------------------------------------- outputs


def output_table(model: VehicleModel) -> dict[str, OutputSpec]:
    """Every output the analyses can report, by name.

    Names: ``<coord>_disp`` / ``_vel`` / ``_acc`` for each coordinate;
    ``driver_vertical_acc`` (z̈s), ``driver_longitudinal_acc`` (h1 θ̈c),
    ``trailer_vertical_acc`` (z̈tlr); ``<element>_stroke`` (Δ, m, positive =
    compression) and ``<element>_stroke_rate``; ``wheel_force<n>`` (dynamic tire
    force k_t(z_n − z_rn) + c_t(ż_n − ż_rn), N, positive = compression).
    """
    n = model.n_batch
    z15 = np.zeros((n, model.n_dof))
    z5 = np.zeros((n, N_AXLES))
    out: dict[str, OutputSpec] = {}

    def add(name: str, unit: str, meaning: str, cx: Any = None, cv: Any = None, ca: Any = None,
            du: Any = None, dv: Any = None) -> None:
        out[name] = OutputSpec(name, unit, meaning,
                               z15 if cx is None else cx, z15 if cv is None else cv,
                               z15 if ca is None else ca, z5 if du is None else du,
                               z5 if dv is None else dv)

    h1 = model.params["geo_h1"]
    e_s = z15.copy()
    e_s[:, IDX["zs"]] = 1.0
    e_c = z15.copy()
    e_c[:, IDX["thc"]] = h1
    e_tl = z15.copy()
    e_tl[:, IDX["ztlr"]] = 1.0
    add("driver_vertical_acc", "m/s^2", "driver seat vertical acceleration z̈s", ca=e_s)
    add("driver_longitudinal_acc", "m/s^2", "driver longitudinal acceleration h1·θ̈c", ca=e_c)
    add("trailer_vertical_acc", "m/s^2", "trailer CG vertical acceleration z̈tlr", ca=e_tl)
    coords = list(COORDINATES) + [
        Coordinate(i, name, ("trailer" if name.startswith("qtlr") else "tractor")
                   + f" frame bending mode {name.lstrip('qtlr')} (modal coordinate)", "m")
        for i, name in enumerate(model.coordinate_names) if i >= N_DOF]
    for c in coords:
        e = z15.copy()
        e[:, c.index] = 1.0
        add(f"{c.name}_disp", c.unit, f"{c.meaning}", cx=e)
        add(f"{c.name}_vel", f"{c.unit}/s", f"{c.meaning}, rate", cv=e)
        add(f"{c.name}_acc", f"{c.unit}/s^2", f"{c.meaning}, acceleration", ca=e)
    for el in model.elements.values():
        du = z5.copy()
        if el.road_index is not None:
            du[:, el.road_index] = -1.0
        add(f"{el.name}_stroke", "m", f"{el.name} deflection (positive = compression)",
            cx=el.g, du=du)
        add(f"{el.name}_stroke_rate", "m/s", f"{el.name} deflection rate", cv=el.g, dv=du)
    for k in range(1, 6):
        el = model.elements[f"tire{k}"]
        du = z5.copy()
        dv = z5.copy()
        du[:, k - 1] = -el.k_N_per_m
        dv[:, k - 1] = -el.c_N_s_per_m
        add(f"wheel_force{k}", "N", f"dynamic tire force of axle {k}",
            cx=el.g * el.k_N_per_m[:, None], cv=el.g * el.c_N_s_per_m[:, None], du=du, dv=dv)
    return out
