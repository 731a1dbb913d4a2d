"""The Table-1 study of the reference paper: how well one fictitious-mass basis reproduces
the natural frequencies of the structure for every actuator stiffness.

For a half model with the actuator spring at its soft stiffness, it computes

* the FM modes (Eq. 1);
* the FM-cleaned modes for the soft and the nominal stiffness (Eqs. 2-5), next to the direct
  finite-element solutions for the same stiffnesses;
* for contrast, the same stiffness changes applied (Eqs. 3-5) to bases computed *without*
  the fictitious mass: the nominal stiffness from the plain soft-actuator modes, and the soft
  stiffness (free play) from the plain nominal-actuator modes, the standard modal approach,
  which cannot represent the disconnected surface.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from aeroservo.structure.fictitious import FictitiousMassBasis
from aeroservo.structure.model import ScalarMass, StructuralModel
from aeroservo.structure.modes import ModalBasis, mac, normal_modes

__all__ = ["FMComparison", "StiffnessCase", "fm_comparison", "fm_comparison_all",
           "table1_summary"]


@dataclass(frozen=True, eq=False)
class StiffnessCase:
    """Cleaned and direct modes for one actuator stiffness."""

    stiffness: float  #: N m/rad (NaN when several springs change: see ``stiffnesses``)
    cleaned: ModalBasis
    direct: ModalBasis
    without_fm: ModalBasis | None = None
    #: spring name -> stiffness (N m/rad) when several springs change together
    stiffnesses: Mapping[str, float] | None = None

    @staticmethod
    def _errors(a: ModalBasis, b: ModalBasis, n_rigid: int) -> np.ndarray:
        fa, fb = a.frequencies[n_rigid:], b.frequencies[n_rigid:]
        return np.abs(fa - fb) / np.abs(fb)

    def frequency_errors(self, n_rigid: int) -> np.ndarray:
        """Relative error of each cleaned elastic frequency against the direct one."""
        return self._errors(self.cleaned, self.direct, n_rigid)

    def without_fm_errors(self, n_rigid: int) -> np.ndarray:
        """Relative error of the frequencies obtained without fictitious masses."""
        if self.without_fm is None:
            raise ValueError("no without-FM solution for this case")
        return self._errors(self.without_fm, self.direct, n_rigid)

    def mac_diagonal(self, n_rigid: int) -> np.ndarray:
        """MAC of each cleaned elastic mode with the direct one of the same order."""
        m = mac(self.cleaned.shapes[:, n_rigid:], self.direct.shapes[:, n_rigid:])
        return np.diag(m).copy()


@dataclass(frozen=True, eq=False)
class FMComparison:
    """The Table-1 comparison for one half model."""

    fm: FictitiousMassBasis
    soft: StiffnessCase
    nominal: StiffnessCase
    n_rigid: int

    def as_dict(self) -> dict:
        """Frequencies (Hz, ascending, rigid-body modes included) in the layout of
        ``aeroservo modes --json``."""

        def hz(b: ModalBasis) -> list[float]:
            return [float(f) for f in b.frequencies]

        out: dict = {"fm": hz(self.fm.fm_modes)}
        for key, case in (("soft", self.soft), ("nominal", self.nominal)):
            out[key] = {"cleaned": hz(case.cleaned), "direct": hz(case.direct)}
            if case.without_fm is not None:
                out[key]["without_fm"] = hz(case.without_fm)
        return out

    def summary(self) -> dict:
        """The error figures of this comparison (:func:`table1_summary`)."""
        return table1_summary(self)


def table1_summary(comparison: FMComparison) -> dict:
    """Error figures of one Table-1 comparison (relative errors; frequencies in Hz).

    Keys: ``n_rigid``; ``max_error_below_40hz`` (largest relative error of an FM-cleaned
    elastic frequency against the direct one, elastic modes below 40 Hz, soft and nominal
    actuator), ``max_error_all_but_highest`` (the same over all elastic modes but the
    highest), ``min_mac`` (smallest MAC of a cleaned elastic mode with the direct one, all
    but the highest); ``aileron_soft_cleaned_hz`` / ``aileron_soft_direct_hz`` (the lowest
    elastic mode with the soft actuator: the free surface's rotation); and, without the
    fictitious mass, ``without_fm_nominal_max_error`` (nominal from the soft basis),
    ``without_fm_soft_max_error`` (soft from the nominal basis) and
    ``without_fm_soft_aileron_hz`` (its lowest elastic mode).
    """
    cmp = comparison
    r = cmp.n_rigid
    out: dict = {"n_rigid": r}
    below, allbut, macs = [], [], []
    for case in (cmp.soft, cmp.nominal):
        f = case.direct.frequencies[r:]
        e = case.frequency_errors(r)
        below.append(float(e[f < 40.0].max(initial=0.0)))
        allbut.append(float(e[:-1].max(initial=0.0)))
        macs.append(float(case.mac_diagonal(r)[:-1].min(initial=1.0)))
    out["max_error_below_40hz"] = max(below)
    out["max_error_all_but_highest"] = max(allbut)
    out["min_mac"] = min(macs)
    out["aileron_soft_cleaned_hz"] = float(cmp.soft.cleaned.frequencies[r])
    out["aileron_soft_direct_hz"] = float(cmp.soft.direct.frequencies[r])
    out["without_fm_nominal_max_error"] = float(np.max(cmp.nominal.without_fm_errors(r)[:-1]))
    out["without_fm_soft_max_error"] = float(np.max(cmp.soft.without_fm_errors(r)[:-1]))
    out["without_fm_soft_aileron_hz"] = float(cmp.soft.without_fm.frequencies[r])
    return out


def _count_rigid(basis: ModalBasis, tol_hz: float) -> int:
    return int(np.sum(np.abs(basis.frequencies) < tol_hz))


def fm_comparison(
    model: StructuralModel,
    actuator: str,
    fictitious_masses: Sequence[ScalarMass],
    nominal_stiffness: float,
    n_modes: int = 17,
    *,
    rigid_tol_hz: float = 1e-3,
) -> FMComparison:
    """Run the Table-1 comparison.

    Parameters
    ----------
    model : half model with the actuator spring ``actuator`` at its soft stiffness.
    fictitious_masses : the fictitious masses of Eq. (1).
    nominal_stiffness : the actuator's nominal stiffness (N m/rad).
    n_modes : modes retained in every basis (rigid-body modes included).
    rigid_tol_hz : frequencies below this (Hz) in the direct soft solution count as rigid.
    """
    return fm_comparison_all(model, {actuator: nominal_stiffness}, fictitious_masses, n_modes,
                             rigid_tol_hz=rigid_tol_hz)


def fm_comparison_all(
    model: StructuralModel,
    nominal_stiffness: Mapping[str, float],
    fictitious_masses: Sequence[ScalarMass],
    n_modes: int = 17,
    *,
    rigid_tol_hz: float = 1e-3,
) -> FMComparison:
    """The Table-1 comparison with several actuator springs changed together: ``model`` has
    every spring named in ``nominal_stiffness`` at its soft stiffness, the nominal case sets
    them all to their nominal stiffness (N m/rad). With one spring this is
    :func:`fm_comparison`."""
    if not nominal_stiffness:
        raise ValueError("fm_comparison_all: no springs given")
    springs = dict(nominal_stiffness)
    soft_k = {name: model.spring(name).stiffness for name in springs}
    fm = FictitiousMassBasis.build(model, n_modes, fictitious_masses)
    direct_soft = normal_modes(model, n_modes, name=f"{model.name} direct soft")
    nominal_model = model
    for name, k in springs.items():
        nominal_model = nominal_model.with_spring_stiffness(name, k)
    direct_nominal = normal_modes(nominal_model, n_modes, name=f"{model.name} direct nominal")
    plain_soft = FictitiousMassBasis.without_fictitious_masses(direct_soft)
    plain_nominal = FictitiousMassBasis.without_fictitious_masses(direct_nominal)

    def one(values: Mapping[str, float]) -> float:
        return float(next(iter(values.values()))) if len(values) == 1 else float("nan")

    soft = StiffnessCase(
        one(soft_k),
        fm.modal_model(name=f"{model.name} FM cleaned soft"),
        direct_soft,
        plain_nominal.modal_model(soft_k, name=f"{model.name} soft without FM"),
        stiffnesses=soft_k,
    )
    nominal = StiffnessCase(
        one(springs),
        fm.modal_model(springs, name=f"{model.name} FM cleaned nominal"),
        direct_nominal,
        plain_soft.modal_model(springs, name=f"{model.name} nominal without FM"),
        stiffnesses=springs,
    )
    n_rigid = _count_rigid(direct_nominal, rigid_tol_hz)
    return FMComparison(fm=fm, soft=soft, nominal=nominal, n_rigid=n_rigid)
