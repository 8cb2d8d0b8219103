"""The result of one right-hand-side evaluation: rates of the fluid particles and step-bound data."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from campaign.sph.budget import N_CONTINUITY_TERMS, N_MOMENTUM_TERMS

__all__ = ["Rates"]


@dataclass
class Rates:
    """dx, dy (m/s: u + du), du, dv (m/s^2), drho (kg/m^3/s) per fluid particle; ``lam`` (Marrone
    lambda), ``surface`` (1 on the free surface), ``acc2`` (|a|^2), ``numax`` (momentum diffusivity, m^2/s)
    and ``nudmax`` (density diffusivity, m^2/s) for the time-step bounds; ``dm`` (kg/m/s), the
    masses' rate with the mass flux on (sph.settings ``mass_flux``), zero otherwise. With the energy
    budget on, ``tu``, ``tv`` (budget.N_MOMENTUM_TERMS x n, m/s^2) and ``trho``
    (budget.N_CONTINUITY_TERMS x n, kg/m^3/s) hold each term's share of du, dv and drho (sph.budget);
    without it they have no columns."""

    dx: np.ndarray
    dy: np.ndarray
    du: np.ndarray
    dv: np.ndarray
    drho: np.ndarray
    lam: np.ndarray
    surface: np.ndarray
    acc2: np.ndarray
    numax: np.ndarray
    nudmax: np.ndarray
    dm: np.ndarray
    tu: np.ndarray
    tv: np.ndarray
    trho: np.ndarray

    @classmethod
    def empty(cls, n: int, budget: bool = False) -> "Rates":
        """Zeroed rates of ``n`` particles, with the energy budget's term arrays when ``budget``."""
        columns = n if budget else 0
        return cls(
            dx=np.zeros(n), dy=np.zeros(n), du=np.zeros(n), dv=np.zeros(n), drho=np.zeros(n),
            lam=np.zeros(n), surface=np.zeros(n, np.int64), acc2=np.zeros(n), numax=np.zeros(n),
            nudmax=np.zeros(n), dm=np.zeros(n), tu=np.zeros((N_MOMENTUM_TERMS, columns)),
            tv=np.zeros((N_MOMENTUM_TERMS, columns)), trho=np.zeros((N_CONTINUITY_TERMS, columns)),
        )

    @property
    def has_budget(self) -> bool:
        """Whether the evaluation filled the energy budget's term arrays."""
        return self.tu.shape[1] == self.dx.size and self.dx.size > 0

    def permuted(self, order: np.ndarray) -> "Rates":
        """The same rates with the particles in ``order`` (an index permutation)."""
        def reorder(values: np.ndarray) -> np.ndarray:
            if values.ndim == 1:
                return values[order]
            return values[:, order] if values.shape[1] else values  # term arrays: particles are columns

        return Rates(**{f.name: reorder(getattr(self, f.name)) for f in fields(self)})

    def mirrored(self, flipped: np.ndarray) -> "Rates":
        """The same rates with the x components (dx, du) negated where ``flipped & 1`` and the y
        components (dy, dv) where ``flipped & 2``: a particle mirrored across a wall."""
        sx = np.where(flipped & 1, -1.0, 1.0)
        sy = np.where(flipped & 2, -1.0, 1.0)
        d = self.as_dict()
        terms = {"tu": d["tu"] * sx, "tv": d["tv"] * sy} if self.has_budget else {}
        return Rates(**{**d, "dx": d["dx"] * sx, "du": d["du"] * sx, "dy": d["dy"] * sy, "dv": d["dv"] * sy, **terms})

    def as_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_dict(cls, data: dict) -> "Rates":
        """Rates from ``as_dict``'s arrays; ``dm`` is zero where absent (a checkpoint from before the
        mass flux, when the masses were fixed), the budget's term arrays empty where absent."""
        empty = cls.empty(0)
        data = {"dm": np.zeros(len(data["dx"])), "tu": empty.tu, "tv": empty.tv, "trho": empty.trho, **data}
        return cls(**{f.name: np.array(data[f.name], copy=True) for f in fields(cls)})
