"""Validation cases: each quantity computed by aeroservo beside its published or independently
derived reference and tolerance (``aeroservo validate``)."""

from collections.abc import Iterable, Sequence

from aeroservo.validation.core import CASES, ValidationResult, register

__all__ = ["CASES", "ValidationResult", "register", "run_cases"]


def run_cases(names: Sequence[str] | None = None) -> Iterable[ValidationResult]:
    """Run the named validation cases (all if none), yielding their results
    (:func:`aeroservo.validation.cases.run_cases`; imported on first use, since it imports
    every case and the models they need)."""
    from aeroservo.validation.cases import run_cases as run

    return run(names)
