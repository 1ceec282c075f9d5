"""Figures of a 6-DOF verification and of a Monte Carlo campaign (matplotlib imported when a
figure is drawn, through :mod:`ascentopt.plotting`)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .statistics import INSERTION_ERRORS

if TYPE_CHECKING:
    from .campaign import MonteCarloResult
    from .nominal import VerificationReport

__all__ = ["save_verification_plot", "save_dispersion_plot"]

#: overlay panels of the verification figure: (series name, factor, label)
_PANELS = (("altitude", 1e-3, "altitude [km]"), ("inertial_speed", 1.0, "inertial speed [m/s]"),
           ("flight_path_angle", 1.0, "flight-path angle [deg]"), ("alpha", 1.0, "angle of attack [deg]"),
           ("dynamic_pressure", 1e-3, "dynamic pressure [kPa]"))

_ERROR_LABELS = {"altitude_km": "altitude error [km]", "speed_m_s": "speed error [m/s]",
                 "flight_path_angle_deg": "flight-path angle error [deg]",
                 "inclination_deg": "inclination error [deg]"}


def save_verification_plot(report: VerificationReport, path: str | Path) -> Path:
    """Six panels against time: altitude, speed, flight-path angle, alpha, q (6-DOF and NLP)
    and the gimbal angles with their limits."""
    from ..plotting import new_figure, save_figure

    flight = report.flight.series
    fig, axes = new_figure(3, 2, figsize=(11, 10), sharex=True)
    for ax, (name, factor, label) in zip(axes.ravel(), _PANELS):
        for k, phase in enumerate(report.reference_series or []):
            if name in phase:
                ax.plot(phase["time"], np.asarray(phase[name]) * factor, color="tab:gray", lw=2.5,
                        alpha=0.6, label="NLP" if k == 0 else None)
        ax.plot(flight["time"], flight[name] * factor, color="tab:blue", lw=1.0, label="6-DOF")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    if report.reference_series:
        axes[1, 1].set_ylim(-1, max(15.0, 1.1 * report.max_alpha_deg))
    ax = axes[2, 1]
    ax.plot(flight["time"], flight["gimbal_pitch"], label="pitch gimbal")
    ax.plot(flight["time"], flight["gimbal_yaw"], label="yaw gimbal")
    for sign in (1, -1):
        ax.axhline(sign * report.gimbal_limit_deg, color="tab:red", ls="--", lw=1,
                   label="limit" if sign > 0 else None)
    ax.set_ylabel("gimbal angle [deg]")
    ax.grid(True, alpha=0.3)
    for ax in axes.ravel():
        ax.legend(fontsize=7, loc="best")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle(f"{report.problem_name}: 6-DOF vs NLP ({'passed' if report.passed else 'failed'})")
    fig.tight_layout()
    return save_figure(fig, path, dpi=90)


def save_dispersion_plot(result: MonteCarloResult, path: str | Path) -> Path:
    """Histograms of the four insertion errors (tolerances dashed), altitude vs speed error,
    and the propellant margin."""
    from matplotlib.patches import Rectangle

    from ..plotting import new_figure, save_figure

    flown = [s for s in result.samples if "insertion_error" in s]
    inserted = np.array([s["status"] == "inserted" for s in flown], bool)
    errors = {k: np.array([s["insertion_error"][k] for s in flown]) for k in INSERTION_ERRORS}
    fig, axes = new_figure(3, 2, figsize=(11, 10))
    for ax, key in zip(axes.ravel()[:4], INSERTION_ERRORS):
        if errors[key].size:
            ax.hist(errors[key], bins=min(40, max(5, errors[key].size // 5)), color="tab:blue", alpha=0.8)
        for sign in (1, -1):
            ax.axvline(sign * result.tolerances[key], color="tab:red", ls="--", lw=1)
        ax.set_xlabel(_ERROR_LABELS[key])
        ax.set_ylabel("samples")
        ax.grid(True, alpha=0.3)
    ax = axes[2, 0]
    if flown:
        ax.scatter(errors["altitude_km"][inserted], errors["speed_m_s"][inserted], s=8, label="inserted")
        ax.scatter(errors["altitude_km"][~inserted], errors["speed_m_s"][~inserted], s=8, c="tab:red",
                   label="missed")
        ax.legend(fontsize=7)
    ax.add_patch(Rectangle((-result.tolerances["altitude_km"], -result.tolerances["speed_m_s"]),
                           2 * result.tolerances["altitude_km"], 2 * result.tolerances["speed_m_s"],
                           fill=False, ec="tab:red", ls="--"))
    ax.set_xlabel(_ERROR_LABELS["altitude_km"])
    ax.set_ylabel(_ERROR_LABELS["speed_m_s"])
    ax.grid(True, alpha=0.3)
    ax = axes[2, 1]
    margins = [s["propellant_margin_kg"] for s in flown]
    if margins:
        ax.hist(margins, bins=min(40, max(5, len(margins) // 5)), color="tab:green", alpha=0.8)
    ax.set_xlabel("propellant left at cut-off [kg]")
    ax.set_ylabel("samples")
    ax.grid(True, alpha=0.3)
    fig.suptitle(f"{result.problem_name}: {result.runs} samples, "
                 f"{100 * result.inserted_fraction:.1f} % inserted, {result.failures} failed")
    fig.tight_layout()
    return save_figure(fig, path, dpi=90)
