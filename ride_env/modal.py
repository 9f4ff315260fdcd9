"""Modal analysis: eigenvalues, frequencies, damping ratios and dominant coordinates.

The eigenproblem is that of the first-order system ẋ = A x (30 states). Each
oscillatory mode is reported once (the eigenvalue with positive imaginary part);
over-damped real modes are reported with ζ = 1 and their pole magnitude.
The dominant coordinates of a mode are those holding at least ``threshold`` of
its kinetic energy share M_ii |φ_i|² / Σ_j M_jj |φ_j|² (at least the largest one),
as in the thesis's Table 4.3.

Modes whose strain energy sits mostly in the penalty springs of "rigid" connections
(elements at least :data:`RIGID_K_N_PER_M` stiff) are flagged ``constraint``: they are
artefacts of modelling a rigid joint as a stiff spring (5.3 and 15.4 kHz for the nominal
vehicle), not vibration modes of the vehicle, and are left out of physical tables.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ride_env.model import N_DOF, VehicleModel, coordinate_names

__all__ = ["RIGID_K_N_PER_M", "Mode", "modal_analysis"]

#: Elements at least this stiff (N/m) are the penalty springs of rigid connections (the
#: config's ``rigid.k_N_per_m``, 1.6e12 N/m nominal); the stiffest physical element of the
#: nominal vehicle, the engine mount, has 1e7 N/m.
RIGID_K_N_PER_M = 1e10


@dataclass(frozen=True)
class Mode:
    """One mode of one configuration.

    Attributes:
        eigenvalue: complex pole λ (rad/s).
        f_hz: undamped natural frequency |λ| / 2π (Hz).
        f_damped_hz: damped frequency |Im λ| / 2π (Hz).
        zeta: damping ratio −Re λ / |λ|.
        shape: displacement part of the eigenvector, normalised so its largest
            component is 1 (complex, 15).
        energy_share: kinetic-energy share of each coordinate (15, sums to 1).
        dominant: names of the dominant coordinates, largest share first.
        constraint: more than half of the mode's strain energy is in penalty springs of
            rigid connections: a modelling artefact, not a vehicle mode.
    """

    eigenvalue: complex
    f_hz: float
    f_damped_hz: float
    zeta: float
    shape: np.ndarray
    energy_share: np.ndarray
    dominant: tuple[str, ...]
    constraint: bool = False

    def to_dict(self) -> dict[str, object]:
        """JSON-ready summary."""
        return {"f_hz": self.f_hz, "f_damped_hz": self.f_damped_hz, "zeta": self.zeta,
                "eigenvalue_re": self.eigenvalue.real, "eigenvalue_im": self.eigenvalue.imag,
                "dominant": list(self.dominant), "constraint": self.constraint,
                "energy_share": {name: float(v) for name, v in zip(
                    coordinate_names((len(self.energy_share) - N_DOF) // 2 + 1),
                    self.energy_share, strict=True)}}


def modal_analysis(model: VehicleModel, threshold: float = 0.2) -> list[list[Mode]]:
    """Modes of every configuration in the batch, sorted by frequency.

    Returns one list of :class:`Mode` per batch member.
    """
    if not 0 < threshold <= 1:
        raise ValueError(f"threshold must be in (0, 1], got {threshold!r}")
    A, _, _ = model.state_space()
    lam, V = np.linalg.eig(A)
    result: list[list[Mode]] = []
    els = list(model.elements.values())
    names = model.coordinate_names
    for b in range(model.n_batch):
        mdiag = np.diag(model.M[b])
        k_el = np.array([float(e.k_N_per_m[b]) for e in els])
        g_el = np.stack([e.g[b] for e in els])  # (n_elements, 15)
        rigid = k_el >= RIGID_K_N_PER_M
        modes: list[Mode] = []
        keep = np.flatnonzero((lam[b].imag > 0) | (np.abs(lam[b].imag) <= 1e-9 * np.abs(lam[b])))
        for k in keep:
            phi = V[b, :model.n_dof, k]
            imax = int(np.argmax(np.abs(phi)))
            shape = phi / phi[imax]
            energy = mdiag * np.abs(phi) ** 2
            share = energy / energy.sum()
            order = np.argsort(-share)
            dom = [names[i] for i in order if share[i] >= threshold] or [names[order[0]]]
            mag = float(np.abs(lam[b, k]))
            strain = k_el * np.abs(g_el @ phi) ** 2  # each element's strain energy (×2)
            total = float(strain.sum())
            constraint = bool(total > 0 and strain[rigid].sum() > 0.5 * total)
            modes.append(Mode(eigenvalue=complex(lam[b, k]), f_hz=mag / (2 * np.pi),
                              f_damped_hz=float(abs(lam[b, k].imag)) / (2 * np.pi),
                              zeta=float(-lam[b, k].real / mag) if mag > 0 else 1.0,
                              shape=shape, energy_share=share, dominant=tuple(dom),
                              constraint=constraint))
        modes.sort(key=lambda m: m.f_hz)
        result.append(modes)
    return result
