"""Vehicle configuration: strict YAML loading into frozen dataclasses.

Every numeric vehicle parameter is a :class:`Param` carrying its value, unit and
provenance (``thesis``, ``inferred``, ``estimated``, ``calibrated``; ``user`` for a
value overridden at run time) with its source. Loading is strict: an unknown key,
a wrong type or a non-physical value raises :class:`ConfigError` naming the key
path, the value, what is allowed and, for typos, the closest valid key.

Shipped configurations are found by name (``load_config("nominal")``) from the
repository's ``configs/`` folder or, in an installed wheel, from the copy the
wheel carries (``ride_env/_configs``).

A configuration file may derive from another one::

    base: nominal
    name: adjusted_axle
    overrides:
      suspension.axle1_k_N_per_m: {value: 406910.0, unit: N/m, provenance: thesis, source: ...}
      options.cab_suspension: full
"""

from __future__ import annotations

import dataclasses
import difflib
import itertools
import math
import numbers
import types
import typing
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, get_args, get_origin, get_type_hints

import yaml

from ride_env._io import one_line
from ride_env._io import short_repr as _r

__all__ = [
    "PROVENANCES",
    "CabMounts",
    "ConfigError",
    "Frames",
    "Geometry",
    "Mass",
    "Operating",
    "Options",
    "Param",
    "Rigid",
    "Rollover",
    "Suspension",
    "TireCatalogue",
    "TireSpec",
    "TireType",
    "Tires",
    "VehicleConfig",
    "config_dir",
    "list_configs",
    "load_config",
    "load_tire_catalogue",
]

PROVENANCES = ("thesis", "inferred", "estimated", "calibrated", "user")


class ConfigError(ValueError):
    """A configuration value or key is invalid; the message names the key path."""


def _did_you_mean(key: str, allowed: typing.Iterable[str]) -> str:
    close = difflib.get_close_matches(str(key)[:200], list(allowed), n=1, cutoff=0.6)
    return f" Did you mean {_r(close[0])}?" if close else ""


#: The longest list of allowed names an error message spells out (characters); a longer
#: one ends in "... (N in all)" (the did-you-mean hint still names the closest key).
ALLOWED_LIST_LIMIT = 160


def _allowed(names: typing.Iterable[Any]) -> str:
    """``a, b, c`` of the allowed names, cut after :data:`ALLOWED_LIST_LIMIT` characters."""
    items = [str(n) for n in names]
    text = ", ".join(items)
    if len(text) <= ALLOWED_LIST_LIMIT:
        return text
    head = text[:ALLOWED_LIST_LIMIT].rsplit(", ", 1)[0]
    return f"{head}, ... ({len(items)} in all)"


def _fmt_path(path: str) -> str:
    return path or "<root>"


# --------------------------------------------------------------------------- Param


def _meta(unit: str, lo: float | None = 0.0, lo_open: bool = True, hi: float | None = None,
          doc: str = "") -> dict[str, Any]:
    """Field metadata: unit and the physical bounds of a parameter's value."""
    return {"unit": unit, "lo": lo, "lo_open": lo_open, "hi": hi, "doc": doc}


@dataclass(frozen=True)
class Param:
    """One numeric parameter with its provenance.

    Attributes:
        value: the number, in ``unit``.
        unit: SI unit (or ``psi`` / ``1``) as written in the YAML.
        provenance: one of :data:`PROVENANCES`.
        source: where the number comes from (table, derivation, public source).
        range: documented plausible range ``(lo, hi)`` of an estimated or calibrated value.
    """

    value: float
    unit: str
    provenance: str
    source: str = ""
    range: tuple[float, float] | None = None

    def with_value(self, value: float, provenance: str = "user", source: str = "") -> Param:
        """A copy with a new value (and provenance ``user`` unless told)."""
        return dataclasses.replace(self, value=float(value), provenance=provenance,
                                   source=source or f"overridden (was {_r(self.value)})")


_PARAM_KEYS = ("value", "unit", "provenance", "source", "range")


def _parse_number(raw: Any, path: str) -> float:
    if isinstance(raw, bool) or not isinstance(raw, int | float):
        if isinstance(raw, str):
            try:
                return float(raw[:400])
            except ValueError:
                pass
        raise ConfigError(f"{_fmt_path(path)}: expected a number, got {_r(raw)}")
    try:
        return float(raw)
    except OverflowError:  # an integer beyond float's range
        raise ConfigError(f"{_fmt_path(path)}: {_r(raw)} is not a finite number") from None


def _parse_param(raw: Any, path: str, meta: Mapping[str, Any]) -> Param:
    if not isinstance(raw, Mapping):
        raise ConfigError(
            f"{_fmt_path(path)}: expected a mapping {{value, unit, provenance, source, range}}, "
            f"got {_r(raw)}")
    for key in raw:
        if key not in _PARAM_KEYS:
            raise ConfigError(f"{path}.{key}: unknown key; allowed: {', '.join(_PARAM_KEYS)}."
                              + _did_you_mean(str(key), _PARAM_KEYS))
    for key in ("value", "unit", "provenance"):
        if key not in raw:
            raise ConfigError(f"{path}.{key}: missing (every parameter needs value, unit and "
                              "provenance)")
    value = _parse_number(raw["value"], f"{path}.value")
    unit = str(raw["unit"])
    if meta.get("unit") is not None and unit != meta["unit"]:
        raise ConfigError(f"{path}.unit: {_r(unit)} is not allowed; this parameter is in "
                          f"{_r(meta['unit'])}")
    prov = raw["provenance"]
    if prov not in PROVENANCES:
        raise ConfigError(f"{path}.provenance: {_r(prov)} is not allowed; allowed: "
                          f"{', '.join(PROVENANCES)}." + _did_you_mean(str(prov), PROVENANCES))
    source = raw.get("source", "")
    if not isinstance(source, str):
        raise ConfigError(f"{path}.source: expected text, got {_r(source)}")
    if prov in ("estimated", "calibrated", "inferred") and not source:
        raise ConfigError(f"{path}.source: an {prov} parameter must name its source")
    rng = raw.get("range")
    if rng is not None:
        if (not isinstance(rng, list | tuple)) or len(rng) != 2:
            raise ConfigError(f"{path}.range: expected [lo, hi], got {_r(rng)}")
        lo, hi = (_parse_number(v, f"{path}.range") for v in rng)
        if not lo <= hi:
            raise ConfigError(f"{path}.range: lo must not exceed hi, got {_r(rng)}")
        rng = (lo, hi)
    elif prov in ("estimated", "calibrated"):
        raise ConfigError(f"{path}.range: an {prov} parameter must state its plausible range "
                          "[lo, hi]")
    _check_bounds(value, f"{path}.value", meta)
    if rng is not None and prov == "calibrated" and not (rng[0] <= value <= rng[1]):
        raise ConfigError(f"{path}.value: calibrated value {_r(value)} lies outside its "
                          f"documented range {list(rng)}")
    return Param(value=value, unit=unit, provenance=prov, source=source, range=rng)


#: Sane range of every numeric parameter by its unit (kind): ``(smallest magnitude of a
#: non-zero value or None, largest magnitude)``. It applies on top of a field's own bounds
#: and refuses numbers no vehicle has (``seat_k_N_per_m = 1e300`` returned finite but
#: meaningless metrics and negative axle loads). The upper limits are generous: the
#: rigid-element penalty stiffness of the shipped configs is 1.6e12 N/m, the heaviest
#: body 26 t.
SANE_RANGE: dict[str, tuple[float | None, float]] = {
    "N/m": (1.0, 1e14),           # springs, including the penalty stiffness of rigid elements
    "N s/m": (None, 1e8),         # dampers (zero allowed)
    "kg": (0.1, 1e6),             # masses
    "kg m^2": (0.01, 1e8),        # pitch inertias
    "m": (None, 100.0),           # stations and heights
    "Hz": (0.01, 1000.0),         # beaming frequencies
    "m/s": (0.1, 100.0),          # speed (100 m/s = 360 km/h)
    "1": (None, 100.0),           # scale factors and ratios
    "psi": (None, 200.0),         # tire pressures
    "N m/rad": (None, 1e12),      # roll stiffnesses (zero allowed where the field says so)
    "deg": (None, 90.0),          # angles
}


def _check_bounds(value: float, path: str, meta: Mapping[str, Any]) -> None:
    if isinstance(value, bool):
        raise ConfigError(f"{path}: expected a number, got {_r(value)}")
    if not math.isfinite(value):
        raise ConfigError(f"{path}: {_r(value)} is not a finite number")
    sane = SANE_RANGE.get(str(meta.get("unit")))
    if sane is not None:
        small, big = sane
        if abs(value) > big or (small is not None and value != 0.0 and abs(value) < small):
            span = (f"{small:g} to {big:g}" if small is not None else f"up to {big:g}")
            raise ConfigError(f"{path}: {_r(value)} is not allowed; parameters in "
                              f"{meta['unit']} must have a magnitude of {span} (the sane "
                              "range of ride_env.config.SANE_RANGE)")
    lo, hi = meta.get("lo"), meta.get("hi")
    if lo is not None:
        bad = value <= lo if meta.get("lo_open", True) else value < lo
        if bad:
            rel = ">" if meta.get("lo_open", True) else ">="
            raise ConfigError(f"{path}: {_r(value)} is not allowed; must be {rel} {lo}"
                              + (f" ({meta['doc']})" if meta.get("doc") else ""))
    if hi is not None and value > hi:
        raise ConfigError(f"{path}: {_r(value)} is not allowed; must be <= {hi}")


def P(unit: str, lo: float | None = 0.0, lo_open: bool = True, hi: float | None = None,
      doc: str = "") -> Any:
    """Declare a :class:`Param` field of a config dataclass with its unit and bounds."""
    return field(metadata=_meta(unit, lo, lo_open, hi, doc))


# --------------------------------------------------------------------------- schema

#: Allowed numbers of bending modes per frame (``frames.n_modes``).
MODE_COUNTS = (1, 2, 3, 4)


@dataclass(frozen=True)
class Options:
    """The thesis program's discrete options (Table 4.1)."""

    seat_suspension: bool = True
    cab_suspension: Literal["none", "front", "rear", "full"] = "rear"
    trailer_load: Literal["loaded", "unloaded"] = "loaded"
    fifth_wheel: Literal["conventional", "suspension"] = "conventional"


@dataclass(frozen=True)
class Operating:
    """Speed and road."""

    speed_m_s: Param = P("m/s", doc="speed must be positive")
    road: str = "smooth_highway"


@dataclass(frozen=True)
class TireSpec:
    """Tire fitted to one axle group."""

    type: str
    pressure_psi: float = field(metadata=_meta("psi", 0.0, True, 200.0))
    per_axle: int = 2


@dataclass(frozen=True)
class Tires:
    """Tires of the steer axle, the drive axles (2, 3) and the trailer axles (4, 5)."""

    steer: TireSpec
    drive: TireSpec
    trailer: TireSpec
    steer_k_scale: Param = P("1")
    drive_k_scale: Param = P("1")
    trailer_k_scale: Param = P("1")
    steer_c_scale: Param = P("1", lo=0.0, lo_open=False)
    drive_c_scale: Param = P("1", lo=0.0, lo_open=False)
    trailer_c_scale: Param = P("1", lo=0.0, lo_open=False)


@dataclass(frozen=True)
class Mass:
    """Masses (kg) and pitch inertias (kg m²); axle masses include wheels and tires."""

    seat_kg: Param = P("kg")
    cab_kg: Param = P("kg")
    cab_pitch_inertia_kg_m2: Param = P("kg m^2")
    engine_kg: Param = P("kg")
    tractor_frame_kg: Param = P("kg")
    tractor_frame_pitch_inertia_kg_m2: Param = P("kg m^2")
    trailer_loaded_kg: Param = P("kg")
    trailer_loaded_pitch_inertia_kg_m2: Param = P("kg m^2")
    trailer_unloaded_kg: Param = P("kg")
    trailer_unloaded_pitch_inertia_kg_m2: Param = P("kg m^2")
    axle1_kg: Param = P("kg")
    axle2_kg: Param = P("kg")
    axle3_kg: Param = P("kg")
    axle4_kg: Param = P("kg")
    axle5_kg: Param = P("kg")


@dataclass(frozen=True)
class Geometry:
    """Stations (m): tractor ones rearward from the tractor's front end, trailer ones
    rearward from the fifth wheel; ``h1_m`` is the driver's height above the cab CG."""

    b_a1_m: Param = P("m")
    b_cf_m: Param = P("m", lo=0.0, lo_open=False)
    b_cab_cg_m: Param = P("m")
    b_seat_m: Param = P("m")
    b_e_m: Param = P("m")
    b_cr_m: Param = P("m")
    a1_m: Param = P("m")
    b_a2_m: Param = P("m")
    b_fw_m: Param = P("m")
    b_a3_m: Param = P("m")
    h1_m: Param = P("m", lo=None)
    trailer_cg_loaded_m: Param = P("m")
    trailer_cg_unloaded_m: Param = P("m")
    b_a4_m: Param = P("m")
    b_a5_m: Param = P("m")


@dataclass(frozen=True)
class Suspension:
    """Seat, engine-mount, axle and fifth-wheel springs (N/m) and dampers (N s/m), per axle."""

    seat_k_N_per_m: Param = P("N/m")
    seat_c_N_s_per_m: Param = P("N s/m", lo_open=False)
    engine_k_N_per_m: Param = P("N/m")
    engine_c_N_s_per_m: Param = P("N s/m", lo_open=False)
    axle1_k_N_per_m: Param = P("N/m")
    axle2_k_N_per_m: Param = P("N/m")
    axle3_k_N_per_m: Param = P("N/m")
    axle4_k_N_per_m: Param = P("N/m")
    axle5_k_N_per_m: Param = P("N/m")
    axle1_c_N_s_per_m: Param = P("N s/m", lo_open=False)
    axle2_c_N_s_per_m: Param = P("N s/m", lo_open=False)
    axle3_c_N_s_per_m: Param = P("N s/m", lo_open=False)
    axle4_c_N_s_per_m: Param = P("N s/m", lo_open=False)
    axle5_c_N_s_per_m: Param = P("N s/m", lo_open=False)
    fifth_wheel_k_N_per_m: Param = P("N/m")
    fifth_wheel_c_N_s_per_m: Param = P("N s/m", lo_open=False)


@dataclass(frozen=True)
class CabMounts:
    """Cab mount springs and dampers for each cab-suspension option (the thesis's Table
    C.4 gives each configuration its own; ``front_k``/``rear_k`` serve the front-only and
    rear-only configurations, ``full_front_k``/``full_rear_k`` the full one)."""

    front_k_N_per_m: Param = P("N/m")
    rear_k_N_per_m: Param = P("N/m")
    full_front_k_N_per_m: Param = P("N/m")
    full_rear_k_N_per_m: Param = P("N/m")
    front_only_front_c_N_s_per_m: Param = P("N s/m", lo_open=False)
    rear_only_rear_c_N_s_per_m: Param = P("N s/m", lo_open=False)
    full_front_c_N_s_per_m: Param = P("N s/m", lo_open=False)
    full_rear_c_N_s_per_m: Param = P("N s/m", lo_open=False)
    rigid_c_N_s_per_m: Param = P("N s/m", lo_open=False)


@dataclass(frozen=True)
class Frames:
    """Bare-frame beaming frequencies (Hz), structural damping ratio and the number of
    bending modes per frame (``n_modes``: 1 = the thesis; 2 … 4 add the higher
    free-free / pinned-free modes, appended after the 15 thesis coordinates)."""

    tractor_beaming_hz: Param = P("Hz")
    trailer_beaming_hz: Param = P("Hz")
    frame_damping_ratio: Param = P("1", lo=0.0, lo_open=False, hi=1.0)
    n_modes: int = 1


@dataclass(frozen=True)
class Rigid:
    """Penalty stiffness of the elements the thesis calls rigid."""

    k_N_per_m: Param = P("N/m")


@dataclass(frozen=True)
class Rollover:
    """Steady-cornering roll model (:mod:`ride_env.rollover`): heights, widths and roll
    stiffnesses the 15-DOF ride model does not have. Heights are above the ground; a
    track is the distance between the centres of the two sides' tires (or dual pairs);
    the auxiliary roll stiffness is the axle's roll stiffness beyond that of its two
    vertical springs at the spring spacing; the secondary stage (bump stops) acts beyond
    the lash angle with ``secondary_roll_ratio`` times the initial roll stiffness."""

    tractor_cg_height_m: Param = P("m")
    trailer_loaded_cg_height_m: Param = P("m")
    trailer_unloaded_cg_height_m: Param = P("m")
    fifth_wheel_height_m: Param = P("m")
    fifth_wheel_width_m: Param = P("m", doc="the width the trailer can rock over")
    fifth_wheel_roll_k_N_m_per_rad: Param = P("N m/rad")
    fifth_wheel_spring_spacing_m: Param = P(
        "m", doc="lateral spacing of the two springs of a fifth-wheel suspension "
                 "(options.fifth_wheel = suspension): roll stiffness k_fw s^2/4 in series with "
                 "the plate's, rocking once a spring unloads")
    secondary_roll_ratio: Param = P("1", lo=1.0, lo_open=False)
    steer_tire_lateral_stiffness_N_per_m: Param = P("N/m")
    drive_tire_lateral_stiffness_N_per_m: Param = P("N/m")
    trailer_tire_lateral_stiffness_N_per_m: Param = P("N/m")
    axle1_track_m: Param = P("m")
    axle1_spring_spacing_m: Param = P("m")
    axle1_roll_centre_height_m: Param = P("m", lo=0.0, lo_open=False)
    axle1_wheel_centre_height_m: Param = P("m")
    axle1_aux_roll_N_m_per_rad: Param = P("N m/rad", lo=0.0, lo_open=False)
    axle1_lash_deg: Param = P("deg", lo=0.0, lo_open=False, hi=30.0)
    axle2_track_m: Param = P("m")
    axle2_spring_spacing_m: Param = P("m")
    axle2_roll_centre_height_m: Param = P("m", lo=0.0, lo_open=False)
    axle2_wheel_centre_height_m: Param = P("m")
    axle2_aux_roll_N_m_per_rad: Param = P("N m/rad", lo=0.0, lo_open=False)
    axle2_lash_deg: Param = P("deg", lo=0.0, lo_open=False, hi=30.0)
    axle3_track_m: Param = P("m")
    axle3_spring_spacing_m: Param = P("m")
    axle3_roll_centre_height_m: Param = P("m", lo=0.0, lo_open=False)
    axle3_wheel_centre_height_m: Param = P("m")
    axle3_aux_roll_N_m_per_rad: Param = P("N m/rad", lo=0.0, lo_open=False)
    axle3_lash_deg: Param = P("deg", lo=0.0, lo_open=False, hi=30.0)
    axle4_track_m: Param = P("m")
    axle4_spring_spacing_m: Param = P("m")
    axle4_roll_centre_height_m: Param = P("m", lo=0.0, lo_open=False)
    axle4_wheel_centre_height_m: Param = P("m")
    axle4_aux_roll_N_m_per_rad: Param = P("N m/rad", lo=0.0, lo_open=False)
    axle4_lash_deg: Param = P("deg", lo=0.0, lo_open=False, hi=30.0)
    axle5_track_m: Param = P("m")
    axle5_spring_spacing_m: Param = P("m")
    axle5_roll_centre_height_m: Param = P("m", lo=0.0, lo_open=False)
    axle5_wheel_centre_height_m: Param = P("m")
    axle5_aux_roll_N_m_per_rad: Param = P("N m/rad", lo=0.0, lo_open=False)
    axle5_lash_deg: Param = P("deg", lo=0.0, lo_open=False, hi=30.0)


@dataclass(frozen=True)
class VehicleConfig:
    """A complete vehicle: options, operating point, tires and every parameter."""

    name: str
    options: Options
    operating: Operating
    tires: Tires
    mass: Mass
    geometry: Geometry
    suspension: Suspension
    cab_mounts: CabMounts
    frames: Frames
    rigid: Rigid
    rollover: Rollover
    description: str = ""

    # ----------------------------------------------------------------- access
    def get(self, key: str) -> Any:
        """The value at a dotted key path (a Param's ``.value`` for numeric parameters)."""
        obj: Any = self
        for i, part in enumerate(key.split(".")):
            if not dataclasses.is_dataclass(obj) or part not in _field_names(type(obj)):
                here = ".".join(key.split(".")[:i])
                allowed = _field_names(type(obj)) if dataclasses.is_dataclass(obj) else ()
                raise ConfigError(f"{key}: unknown key {_r(part)} under {_fmt_path(here)}; "
                                  f"allowed: {_allowed(allowed)}." + _did_you_mean(part, allowed))
            obj = getattr(obj, part)
        return obj.value if isinstance(obj, Param) else obj

    def replace(self, updates: Mapping[str, Any] | None = None, **kw: Any) -> VehicleConfig:
        """A copy with values replaced by dotted key (``{"mass.cab_kg": 1300.0}``).

        A number given for a :class:`Param` replaces its value (provenance ``user``);
        a full ``{value, unit, provenance, ...}`` mapping replaces the whole parameter.
        The result is validated as strictly as a loaded file.
        """
        updates = dict(updates or {}, **kw)
        raw = to_raw(self)
        for key, value in updates.items():
            _apply_override(raw, key, value)
        return _parse_vehicle(raw, catalogue=load_tire_catalogue())

    def with_values(self, updates: Mapping[str, float]) -> VehicleConfig:
        """Fast copy with numeric parameter values replaced by dotted key (provenance ``user``).

        Only :class:`Param` values (and plain float fields) may be given; each value
        is checked against the field's physical bounds and the cross-field checks
        are run. This is the path parameter sweeps use (≈ 20× faster than
        :meth:`replace`).
        """
        cfg: Any = self
        for key, value in updates.items():
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise ConfigError(f"{key}: expected a number, got {_r(value)}; use replace() "
                                  "for options and names")
            cfg = _replace_path(cfg, key.split("."), float(value), key)
        _validate_vehicle(cfg, load_tire_catalogue())
        return cfg

    def params(self) -> dict[str, Param]:
        """Every numeric parameter by dotted key."""
        out: dict[str, Param] = {}

        def walk(obj: Any, prefix: str) -> None:
            for f in dataclasses.fields(obj):
                v = getattr(obj, f.name)
                k = f"{prefix}{f.name}"
                if isinstance(v, Param):
                    out[k] = v
                elif dataclasses.is_dataclass(v):
                    walk(v, k + ".")

        walk(self, "")
        return out

    def to_dict(self) -> dict[str, Any]:
        """Plain nested dict, as a YAML file would hold it."""
        return to_raw(self)


@dataclass(frozen=True)
class TireType:
    """One catalogue tire; stiffness law ``k(p) = k_ref (φ + (1 − φ) p / p_ref)``."""

    description: str
    k_ref_N_per_m: Param = P("N/m")
    p_ref_psi: Param = P("psi")
    c_N_s_per_m: Param = P("N s/m", lo_open=False)
    carcass_fraction: Param = P("1", lo=0.0, lo_open=False, hi=1.0)

    def stiffness_N_per_m(self, pressure_psi: float) -> float:
        """Vertical stiffness of one tire (N/m) at an inflation pressure (psi)."""
        phi = self.carcass_fraction.value
        return self.k_ref_N_per_m.value * (phi + (1.0 - phi) * pressure_psi
                                           / self.p_ref_psi.value)


@dataclass(frozen=True)
class TireCatalogue:
    """The tire types a configuration may name."""

    law: str
    tires: dict[str, TireType]


# --------------------------------------------------------------------------- parsing


def _field_names(cls: type) -> tuple[str, ...]:
    return tuple(f.name for f in dataclasses.fields(cls))


def _parse_dataclass(cls: type, raw: Any, path: str) -> Any:
    if not isinstance(raw, Mapping):
        raise ConfigError(f"{_fmt_path(path)}: expected a mapping for {cls.__name__}, "
                          f"got {_r(raw)}")
    names = _field_names(cls)
    for key in raw:
        if key not in names:
            raise ConfigError(f"{_join(path, _key_text(key))}: unknown key; "
                              f"allowed under {_fmt_path(path)}: {_allowed(names)}."
                              + _did_you_mean(str(key), names))
    hints = get_type_hints(cls)
    kwargs: dict[str, Any] = {}
    for f in dataclasses.fields(cls):
        sub = _join(path, f.name)
        if f.name not in raw:
            if f.default is not dataclasses.MISSING:
                continue
            raise ConfigError(f"{sub}: missing required key")
        kwargs[f.name] = _parse_value(hints[f.name], raw[f.name], sub, f.metadata)
    return cls(**kwargs)


def _key_text(key: Any) -> str:
    """A mapping key as an error message shows it: as it is when it is a plain printable
    name, else its repr (a key such as ``"\\n"`` or ``" "`` must not break the one-line
    message or vanish), cut to :data:`MAX_KEY_CHARS`."""
    k = str(key)[:MAX_KEY_CHARS]
    return k if k and k.isprintable() and k.strip() == k else repr(k)


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _parse_value(tp: Any, raw: Any, path: str, meta: Mapping[str, Any]) -> Any:
    origin = get_origin(tp)
    if tp is Param:
        return _parse_param(raw, path, meta)
    if dataclasses.is_dataclass(tp):
        return _parse_dataclass(tp, raw, path)
    if origin is Literal:
        allowed = get_args(tp)
        if raw not in allowed:
            raise ConfigError(f"{path}: {_r(raw)} is not allowed; allowed: "
                              f"{', '.join(map(str, allowed))}." + _did_you_mean(str(raw), allowed))
        return raw
    if tp is bool:
        if not isinstance(raw, bool):
            raise ConfigError(f"{path}: expected true or false, got {_r(raw)}")
        return raw
    if tp is int:
        if isinstance(raw, bool) or not isinstance(raw, int):
            raise ConfigError(f"{path}: expected a whole number, got {_r(raw)}")
        if raw <= 0:
            raise ConfigError(f"{path}: {_r(raw)} is not allowed; must be a positive whole number")
        return raw
    if tp is float:
        value = _parse_number(raw, path)
        _check_bounds(value, path, meta)
        return value
    if tp is str:
        if not isinstance(raw, str):
            raise ConfigError(f"{path}: expected text, got {_r(raw)}")
        return raw
    if origin in (typing.Union, types.UnionType):  # pragma: no cover - not used yet
        raise ConfigError(f"{path}: unsupported union type")
    raise TypeError(f"unsupported schema type {_r(tp)} at {path}")  # pragma: no cover


def _parse_vehicle(raw: Any, catalogue: TireCatalogue) -> VehicleConfig:
    cfg: VehicleConfig = _parse_dataclass(VehicleConfig, raw, "")
    _validate_vehicle(cfg, catalogue)
    return cfg


def _validate_vehicle(cfg: VehicleConfig, catalogue: TireCatalogue) -> None:
    """Cross-field checks: tire types, road name, ordering of stations."""
    from ride_env import road as road_mod  # local: keeps config importable alone

    for group in ("steer", "drive", "trailer"):
        spec: TireSpec = getattr(cfg.tires, group)
        if spec.type not in catalogue.tires:
            raise ConfigError(f"tires.{group}.type: {_r(spec.type)} is not in the tire catalogue; "
                              f"allowed: {', '.join(catalogue.tires)}."
                              + _did_you_mean(spec.type, catalogue.tires))
        if spec.per_axle not in (1, 2, 4):
            raise ConfigError(f"tires.{group}.per_axle: {_r(spec.per_axle)} is not allowed; "
                              "allowed: 1, 2, 4")
    if cfg.frames.n_modes not in MODE_COUNTS:
        raise ConfigError(f"frames.n_modes: {_r(cfg.frames.n_modes)} is not allowed; allowed: "
                          f"{', '.join(map(str, MODE_COUNTS))} (1 = the thesis's first mode)")
    names = road_mod.ROAD_NAMES
    if cfg.operating.road.lower() not in names:
        raise ConfigError(f"operating.road: {_r(cfg.operating.road)} is not allowed; allowed: "
                          f"{_allowed(names)}." + _did_you_mean(cfg.operating.road, names))
    g = cfg.geometry
    order = [("b_a1_m", g.b_a1_m.value), ("b_a2_m", g.b_a2_m.value), ("b_a3_m", g.b_a3_m.value)]
    for (n0, v0), (n1, v1) in itertools.pairwise(order):
        if not v0 < v1:
            raise ConfigError(f"geometry.{n1}: {_r(v1)} is not allowed; must lie behind "
                              f"geometry.{n0} = {_r(v0)}")
    if not g.b_cf_m.value < g.b_cab_cg_m.value < g.b_cr_m.value:
        raise ConfigError(f"geometry.b_cab_cg_m: {_r(g.b_cab_cg_m.value)} is not allowed; the cab "
                          "CG must lie between the front (b_cf_m) and rear (b_cr_m) mounts")
    if not g.b_a1_m.value < g.b_fw_m.value <= g.b_a3_m.value:
        raise ConfigError(f"geometry.b_fw_m: {_r(g.b_fw_m.value)} is not allowed; the fifth wheel "
                          "must lie between axle 1 and axle 3 (b_a1_m < b_fw_m <= b_a3_m)")
    if not g.b_a1_m.value < g.a1_m.value < g.b_a3_m.value:
        raise ConfigError(f"geometry.a1_m: {_r(g.a1_m.value)} is not allowed; the tractor CG must "
                          "lie between axle 1 and axle 3")
    if not g.b_a4_m.value < g.b_a5_m.value:
        raise ConfigError(f"geometry.b_a5_m: {_r(g.b_a5_m.value)} is not allowed; must lie behind "
                          f"geometry.b_a4_m = {_r(g.b_a4_m.value)}")
    for key in ("trailer_cg_loaded_m", "trailer_cg_unloaded_m"):
        v = getattr(g, key).value
        if not 0.0 < v < g.b_a5_m.value:
            raise ConfigError(f"geometry.{key}: {_r(v)} is not allowed; the trailer CG must lie "
                              "between the fifth wheel and axle 5")


def to_raw(obj: Any) -> Any:
    """Dataclass tree -> plain dicts/lists (YAML-ready)."""
    if isinstance(obj, Param):
        d: dict[str, Any] = {"value": obj.value, "unit": obj.unit, "provenance": obj.provenance,
                             "source": obj.source}
        if obj.range is not None:
            d["range"] = list(obj.range)
        return d
    if dataclasses.is_dataclass(obj):
        return {f.name: to_raw(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, dict):
        return {k: to_raw(v) for k, v in obj.items()}
    return obj


def _replace_path(obj: Any, parts: list[str], value: float, key: str) -> Any:
    """dataclasses.replace along a dotted path, validating the new leaf value."""
    head = parts[0]
    names = _field_names(type(obj)) if dataclasses.is_dataclass(obj) else ()
    if head not in names:
        raise ConfigError(f"{key}: unknown key {_r(head)}; allowed here: {_allowed(names)}."
                          + _did_you_mean(head, names))
    cur = getattr(obj, head)
    fmeta = next(f.metadata for f in dataclasses.fields(obj) if f.name == head)
    if len(parts) > 1:
        if not dataclasses.is_dataclass(cur) or isinstance(cur, Param):
            raise ConfigError(f"{key}: {_r(head)} has no sub-keys")
        new = _replace_path(cur, parts[1:], value, key)
    elif isinstance(cur, Param):
        _check_bounds(value, key, fmeta)
        new = cur.with_value(value)
    elif isinstance(cur, float):
        _check_bounds(value, key, fmeta)
        new = value
    else:
        raise ConfigError(f"{key}: {_r(cur)} is not a numeric parameter; use replace() for "
                          "options and names")
    return dataclasses.replace(obj, **{head: new})


#: The longest dotted key a config can have is 46 characters; anything much longer is not
#: a key (and would be echoed in the error).
MAX_KEY_CHARS = 200


def _apply_override(raw: dict[str, Any], key: Any, value: Any) -> None:
    if not isinstance(key, str) or len(key) > MAX_KEY_CHARS:
        raise ConfigError(f"overrides: {_r(key)} is not a dotted config key (such as "
                          "mass.cab_kg)")
    parts = key.split(".")
    node: Any = raw
    for i, part in enumerate(parts[:-1]):
        if not isinstance(node, dict) or part not in node:
            allowed = list(node) if isinstance(node, dict) else []
            raise ConfigError(f"{key}: unknown key {_r(part)} under "
                              f"{_fmt_path('.'.join(parts[:i]))}; allowed: {_allowed(allowed)}."
                              + _did_you_mean(part, allowed))
        node = node[part]
    last = parts[-1]
    if not isinstance(node, dict) or last not in node:
        allowed = list(node) if isinstance(node, dict) else []
        raise ConfigError(f"{key}: unknown key {_r(last)} under "
                          f"{_fmt_path('.'.join(parts[:-1]))}; allowed: {_allowed(allowed)}."
                          + _did_you_mean(last, allowed))
    old = node[last]
    if isinstance(old, dict) and "value" in old and not isinstance(value, Mapping):
        new = dict(old)
        new["value"] = value
        new["provenance"] = "user"
        new["source"] = f"overridden at run time (was {_r(old['value'])})"
        node[last] = new
    else:
        node[last] = value


# --------------------------------------------------------------------------- files


def config_dir() -> Path:
    """The folder of shipped configurations (repository ``configs/`` or the wheel's copy)."""
    here = Path(__file__).resolve().parent
    for cand in (here / "_configs", here.parent / "configs"):
        if (cand / "vehicle").is_dir():
            return cand
    raise ConfigError(f"shipped configurations not found next to {here}")  # pragma: no cover


def list_configs() -> list[str]:
    """Names of the shipped vehicle configurations."""
    return sorted(p.stem for p in (config_dir() / "vehicle").glob("*.yaml"))


#: Limits of every YAML input (config files, ``--set`` values, training and tuned-parameter
#: files). The shipped files are at most 27 kB and 6 levels deep; the limits leave 70x and
#: 10x that room while keeping the pure-Python parser under a second and its recursion far
#: from Python's limit (a 5,000-deep nesting was a RecursionError).
MAX_YAML_BYTES = 2_000_000
MAX_YAML_DEPTH = 64


def _where(mark: Any) -> str:
    src = getattr(mark, "name", "") or ""
    line = getattr(mark, "line", 0) + 1
    return (f"{src}, " if src and not src.startswith("<") else "") + f"line {line}"


class StrictLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that refuses a mapping with a duplicated key (PyYAML keeps the
    last one silently), naming the key and its line; refuses anchors and aliases
    (``&name`` / ``*name``: a few hundred bytes of nested aliases expand to gigabytes, the
    "billion laughs"; no config needs them) and nesting deeper than
    :data:`MAX_YAML_DEPTH`."""

    _depth = 0

    def compose_node(self, parent: Any, index: Any) -> Any:
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent) or getattr(event, "anchor", None) is not None:
            raise ConfigError(f"{_where(event.start_mark)}: YAML anchors and aliases (&name, "
                              "*name) are not allowed in a config; write the value out")
        self._depth += 1
        try:
            if self._depth > MAX_YAML_DEPTH:
                raise ConfigError(f"{_where(event.start_mark)}: nested more than "
                                  f"{MAX_YAML_DEPTH} levels deep; a config is a few levels deep")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            line = key_node.start_mark.line + 1
            try:
                first = seen.get(key)
                seen.setdefault(key, line)
            except TypeError:  # unhashable key: SafeLoader reports it below
                continue
            if first is not None:
                raise ConfigError(f"{_where(key_node.start_mark)}: duplicated key {_r(key)} "
                                  f"(first at line {first}); each key may appear only once")
        return super().construct_mapping(node, deep=deep)


def yaml_load(stream: Any) -> Any:
    """Parse YAML like ``yaml.safe_load`` but strictly (:class:`StrictLoader`: no duplicated
    keys, anchors, aliases or deep nesting; at most :data:`MAX_YAML_BYTES`).

    Raises:
        ConfigError: what is wrong, on one line, with the line number.
    """
    if isinstance(stream, bytes | str) and len(stream) > MAX_YAML_BYTES:
        raise ConfigError(f"YAML text of {len(stream):,} characters; at most "
                          f"{MAX_YAML_BYTES:,} are read")
    try:
        return yaml.load(stream, Loader=StrictLoader)  # a SafeLoader subclass: no object tags
    except ConfigError:
        raise
    except yaml.YAMLError as exc:
        text = str(exc).replace(' in "<unicode string>",', "")
        raise ConfigError(f"not valid YAML: {one_line(text, 300)}") from None
    except (ValueError, OverflowError, RecursionError) as exc:  # e.g. a 5,000-digit integer
        raise ConfigError(f"not valid YAML: {one_line(exc, 200)}") from None


def read_yaml_file(path: str | Path, what: str = "") -> Any:
    """A YAML file parsed by :func:`yaml_load`; every problem (missing, a folder, not
    readable, too large, not UTF-8 text, not valid YAML) is a :class:`ConfigError` naming
    the file (``what``: the option or role, e.g. ``"--tuned"``, put first)."""
    p = Path(path)
    name = f"{what} {_r(str(p))}" if what else str(p)
    try:
        size = p.stat().st_size
        if p.is_dir():
            raise ConfigError(f"{name}: is a folder, not a YAML file")
        if size > MAX_YAML_BYTES:
            raise ConfigError(f"{name}: {size:,} bytes; a YAML input may have at most "
                              f"{MAX_YAML_BYTES:,}")
        text = p.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{name}: no such file") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{name}: not UTF-8 text (byte {exc.start}: {exc.reason}); save "
                          "it as UTF-8") from None
    except OSError as exc:
        raise ConfigError(f"{name}: cannot read it: {exc.strerror or exc}") from None
    try:
        return yaml_load(text)
    except ConfigError as exc:
        raise ConfigError(f"{name}: {exc}") from None


def _read_yaml(path: Path) -> Any:
    return read_yaml_file(path)


def _resolve_path(name_or_path: str | Path) -> Path:
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml"):
        if not p.is_file():
            hint = ""
            if (config_dir() / "vehicle" / p.name).is_file():  # e.g. configs/vehicle/x.yaml
                hint = (f"; the shipped config of that name is given by its name: "
                        f"{p.stem!r}")
            raise ConfigError(f"config file {_r(str(p))} does not exist{hint}")
        return p
    cand = config_dir() / "vehicle" / f"{name_or_path}.yaml"
    if cand.is_file():
        return cand
    names = list_configs()
    raise ConfigError(f"config {_r(str(name_or_path))} not found; shipped configs: "
                      f"{_allowed(names)}." + _did_you_mean(str(name_or_path), names))


def _load_raw(name_or_path: str | Path, depth: int = 0) -> dict[str, Any]:
    if depth > 8:
        raise ConfigError(f"{name_or_path}: 'base' chain is too deep (cycle?)")
    path = _resolve_path(name_or_path)
    raw = _read_yaml(path)
    if not isinstance(raw, dict):
        raise ConfigError(f"{path}: expected a mapping at the top level, got {_r(raw)}")
    if "base" not in raw:
        if "overrides" in raw:
            raise ConfigError(f"{path}: 'overrides' needs a 'base' configuration")
        roll = raw.get("rollover")
        nominal = _resolve_path("nominal")
        if (roll is None or isinstance(roll, dict)) and path.resolve() != nominal.resolve():
            # a vehicle file written before the roll model (no section), or before a key
            # was added to it: the nominal vehicle's value of each missing key, said so
            ref = _read_yaml(nominal)["rollover"]
            missing = sorted(set(ref) - set(roll or {}))
            if missing:
                import warnings

                what = ("no 'rollover' section; using the nominal vehicle's roll parameters "
                        "(ride_env.rollover)" if roll is None else
                        f"rollover section without {', '.join(missing)}; using the nominal "
                        "vehicle's value")
                warnings.warn(f"{path}: {what}", stacklevel=3)
                raw["rollover"] = {**(roll or {}), **{k: ref[k] for k in missing}}
        cm = raw.get("cab_mounts")
        if isinstance(cm, dict) and not {"full_front_k_N_per_m", "full_rear_k_N_per_m"} & set(cm):
            # a vehicle file written before the full cab had its own springs (issue 13):
            # the full cab uses the front-only and rear-only springs, as it did then
            import warnings

            warnings.warn(f"{path}: no cab_mounts.full_front_k_N_per_m / full_rear_k_N_per_m; "
                          "the full cab uses front_k_N_per_m and rear_k_N_per_m", stacklevel=3)
            for side in ("front", "rear"):
                src = cm.get(f"{side}_k_N_per_m")
                if isinstance(src, dict):
                    cm[f"full_{side}_k_N_per_m"] = {
                        **src, "provenance": "inferred",
                        "source": f"equal to cab_mounts.{side}_k_N_per_m (file predates the "
                                  "full cab's own springs)"}
        return raw
    extra = set(raw) - {"base", "name", "description", "overrides"}
    if extra:
        allowed = ("base", "name", "description", "overrides")
        k = sorted(extra)[0]
        raise ConfigError(f"{k}: unknown key in a derived config; allowed: {_allowed(allowed)}."
                          + _did_you_mean(k, allowed))
    base_ref = raw["base"]
    if not isinstance(base_ref, str) or not base_ref.strip():
        raise ConfigError(f"{path}: base: expected a shipped config name or a YAML path, got "
                          f"{_r(base_ref)}")
    base_path = (path.parent / base_ref) if str(base_ref).endswith((".yaml", ".yml")) else base_ref
    merged = _load_raw(base_path, depth + 1)
    merged["name"] = raw.get("name", path.stem)
    if "description" in raw:
        merged["description"] = raw["description"]
    overrides = raw.get("overrides") or {}
    if not isinstance(overrides, dict):
        raise ConfigError(f"overrides: expected a mapping of dotted keys, got {_r(overrides)}")
    for key, value in overrides.items():
        _apply_override(merged, key if isinstance(key, str) else _r(key), value)
    return merged


def load_config(name_or_path: str | Path = "nominal",
                overrides: Mapping[str, Any] | None = None) -> VehicleConfig:
    """Load a vehicle configuration by shipped name or YAML path, strictly validated.

    Args:
        name_or_path: a shipped name (``"nominal"``, see :func:`list_configs`) or a path.
        overrides: dotted key -> value replacements applied before validation.

    Raises:
        ConfigError: unknown key, wrong type, non-physical value; the message names the
            key path, the value, what is allowed and a close match for typos.
    """
    raw = _load_raw(name_or_path)
    for key, value in (overrides or {}).items():
        _apply_override(raw, key, value)
    return _parse_vehicle(raw, load_tire_catalogue())


_CATALOGUE: TireCatalogue | None = None


def load_tire_catalogue() -> TireCatalogue:
    """The shipped tire catalogue (``configs/tires/catalogue.yaml``), cached."""
    global _CATALOGUE
    if _CATALOGUE is None:
        path = config_dir() / "tires" / "catalogue.yaml"
        raw = _read_yaml(path)
        if not isinstance(raw, dict) or set(raw) != {"law", "tires"}:
            raise ConfigError(f"{path}: expected keys 'law' and 'tires'")
        if raw["law"] != "linear_in_pressure":
            raise ConfigError(f"{path}: law {_r(raw['law'])} is not allowed; allowed: "
                              "linear_in_pressure")
        tires = {name: _parse_dataclass(TireType, spec, f"tires.{name}")
                 for name, spec in raw["tires"].items()}
        _CATALOGUE = TireCatalogue(law=raw["law"], tires=tires)
    return _CATALOGUE


def parse_set_options(texts: Sequence[str]) -> dict[str, Any] | None:
    """Parse repeated CLI ``--set KEY=VALUE`` options into load_config overrides (None if none)."""
    return dict(parse_set_option(t) for t in texts) or None


def parse_set_option(text: str) -> tuple[str, Any]:
    """Parse a CLI ``KEY=VALUE`` (VALUE as YAML: numbers, true/false, words)."""
    if "=" not in text:
        raise ConfigError(f"--set {_r(text)}: expected KEY=VALUE, e.g. mass.cab_kg=1300")
    key, _, val = text.partition("=")
    key = key.strip()
    if not key or len(key) > MAX_KEY_CHARS or any(c.isspace() for c in key):
        raise ConfigError(f"--set {_r(text)}: {_r(key)} is not a config key (a dotted path "
                          "such as mass.cab_kg)")
    try:
        value = yaml_load(val)
    except ConfigError as exc:
        raise ConfigError(f"--set {_r(text)}: the value is {exc}") from None
    return key, value
