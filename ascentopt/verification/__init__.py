"""Verification of an optimal ascent in 6-DOF: one nominal flight compared with the NLP
(:func:`verify`) and a seeded Monte Carlo campaign under the mission's dispersions
(:func:`run_montecarlo`), with a flight-performance reserve sized from it."""

from .campaign import MonteCarloResult, run_montecarlo
from .dispersions import draw_inputs, perturbation_from_inputs
from .nominal import (
    ALPHA_DYNAMIC_PRESSURE,
    VerificationReport,
    insertion_errors,
    tolerances_of,
    verify,
    within_tolerances,
)
from .plots import save_dispersion_plot, save_verification_plot
from .reserve import propellant_needed, size_propellant_reserve
from .samples import LOSS_OF_CONTROL_DEG

__all__ = [
    "ALPHA_DYNAMIC_PRESSURE",
    "LOSS_OF_CONTROL_DEG",
    "MonteCarloResult",
    "VerificationReport",
    "draw_inputs",
    "insertion_errors",
    "perturbation_from_inputs",
    "propellant_needed",
    "run_montecarlo",
    "save_dispersion_plot",
    "save_verification_plot",
    "size_propellant_reserve",
    "tolerances_of",
    "verify",
    "within_tolerances",
]
