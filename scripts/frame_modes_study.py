"""Effect of higher frame bending modes (``frames.n_modes``) on the nominal results and
the beaming studies (issue 13; the thesis's recommendation 2).

For n_modes = 1 (the thesis), 2 and 3: the nominal ride values (thesis band method,
60 mph, Smooth Highway), the frame modes below 200 Hz, and the grid optimum (J at
K1 = 0.5, against the nominal vehicle with the same n_modes) of the thesis's two beaming
studies: tractor against trailer beaming (``opt_beam_freq.m``) and trailer axle
stiffness against trailer beaming (``opt_tlr_axlebeam.m``), 10–30 Hz.

Usage::

    python scripts/frame_modes_study.py [--n 11] [--json docs/figures/frame_modes.json]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from ride_env import build_model, load_config, modal_analysis, ride_metrics
from ride_env._io import atomic_write_text
from ride_env.config import VehicleConfig


def _metrics(cfgs: list[VehicleConfig]) -> np.ndarray:
    r = ride_metrics(cfgs, method="thesis_bands")
    return np.stack([r.driver_a_wz, r.driver_a_wx, r.driver_a_v, r.trailer_a_wz], axis=1)


def _grid_best(nom: VehicleConfig, xk: str, xs: np.ndarray, yk: str, ys: np.ndarray,
               ref: np.ndarray, links: dict[str, str]) -> dict:
    cfgs = []
    for x in xs:
        for y in ys:
            v = {xk: float(x), yk: float(y)}
            v.update({t: v[s] for t, s in links.items()})
            cfgs.append(nom.with_values(v))
    m = _metrics(cfgs)
    j = 0.5 * m[:, 2] / ref[2] + 0.5 * m[:, 3] / ref[3]
    i = int(np.argmin(j))
    return {xk: float(xs[i // len(ys)]), yk: float(ys[i % len(ys)]), "J": float(j[i]),
            "driver_a_v": float(m[i, 2]), "trailer_a_wz": float(m[i, 3])}


def study(n: int = 11, counts: tuple[int, ...] = (1, 2, 3)) -> dict:
    """The numbers of the module docstring, per n_modes."""
    out: dict = {}
    beams = np.linspace(10.0, 30.0, n)
    for nm in counts:
        nom = load_config("nominal").replace({"frames.n_modes": nm})
        ref = _metrics([nom])[0]
        modes = modal_analysis(build_model(nom))[0]
        frame = [{"f_hz": round(m.f_hz, 2), "dominant": list(m.dominant)} for m in modes
                 if m.f_hz < 200 and any(d.startswith("q") for d in m.dominant)]
        k4 = nom.get("suspension.axle4_k_N_per_m")
        out[str(nm)] = {
            "nominal": dict(zip(("driver_a_wz", "driver_a_wx", "driver_a_v", "trailer_a_wz"),
                                map(float, ref), strict=True)),
            "frame_modes": frame,
            "beaming_best_J05": _grid_best(nom, "frames.tractor_beaming_hz", beams,
                                           "frames.trailer_beaming_hz", beams, ref, {}),
            "trailer_axle_beaming_best_J05": _grid_best(
                nom, "suspension.axle4_k_N_per_m", np.linspace(0.7 * k4, 1.3 * k4, n),
                "frames.trailer_beaming_hz", beams, ref,
                {"suspension.axle5_k_N_per_m": "suspension.axle4_k_N_per_m"}),
        }
    return out


def markdown(res: dict) -> str:
    """Two tables: nominal values and the beaming optima per n_modes."""
    lines = ["| n_modes | driver a_wz | a_wx | a_v | trailer a_wz | frame modes < 200 Hz (Hz) |",
             "|---|---|---|---|---|---|"]
    for nm, r in res.items():
        v = r["nominal"]
        fm = ", ".join(f"{m['f_hz']:.1f} ({'/'.join(m['dominant'])})" for m in r["frame_modes"])
        lines.append(f"| {nm} | {v['driver_a_wz']:.3f} | {v['driver_a_wx']:.3f} | "
                     f"{v['driver_a_v']:.3f} | {v['trailer_a_wz']:.3f} | {fm} |")
    lines += ["", "| n_modes | beaming study: best (tractor, trailer) Hz, J(0.5) | "
              "trailer axle k × beaming: best k4 (kN/m), trailer Hz, J(0.5) |", "|---|---|---|"]
    for nm, r in res.items():
        b, t = r["beaming_best_J05"], r["trailer_axle_beaming_best_J05"]
        lines.append(f"| {nm} | {b['frames.tractor_beaming_hz']:.0f}, "
                     f"{b['frames.trailer_beaming_hz']:.0f} Hz, {b['J']:.3f} | "
                     f"{t['suspension.axle4_k_N_per_m'] / 1e3:.0f}, "
                     f"{t['frames.trailer_beaming_hz']:.0f} Hz, {t['J']:.3f} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=11, help="grid points per axis (default 11)")
    ap.add_argument("--json", default=None, help="write the numbers to this JSON file")
    args = ap.parse_args(argv)
    res = study(args.n)
    print(markdown(res))
    if args.json:
        atomic_write_text(Path(args.json), json.dumps(res, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
