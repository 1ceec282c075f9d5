"""Body-axis aerodynamic forces, moments and angles from the coefficients (thesis eqs. 2.24-2.27)."""

from __future__ import annotations

import casadi

from ...symbolic import Numeric
from ._common import _apply_elementwise


def aerodynamic_forces_body(dynamic_pressure: Numeric, axial_coefficient: Numeric, normal_coefficient: Numeric,
                            reference_area: Numeric, alpha_plane_angle: Numeric) -> tuple[Numeric, Numeric, Numeric]:
    """Body-axis aerodynamic force ``(F_x, F_y, F_z)`` in N (eqs. 2.24-2.25)::

        F_x = -q S C_A,   F_y = -q S C_N sin(phi),   F_z = -q S C_N cos(phi)

    q dynamic pressure (Pa), S reference area (m^2), phi the aerodynamic roll angle of the
    alpha plane (rad, from body +z towards +y). The thesis prints sin(phi) in F_z too; it
    must be cos(phi) (see the module docstring). Returns a tuple (floats, numpy arrays or
    CasADi expressions).
    """
    def expression(q: Numeric, axial: Numeric, normal: Numeric, area: Numeric,
                   phi: Numeric) -> tuple[Numeric, Numeric, Numeric]:
        force = q * area
        return (-force * axial, -force * normal * casadi.sin(phi),
                -force * normal * casadi.cos(phi))

    return _apply_elementwise(expression, dynamic_pressure, axial_coefficient,
                              normal_coefficient, reference_area, alpha_plane_angle)


def aerodynamic_moments_body(dynamic_pressure: Numeric, normal_coefficient: Numeric, moment_coefficient: Numeric,
                             reference_area: Numeric, reference_length: Numeric, centre_of_mass_offset: Numeric,
                             alpha_plane_angle: Numeric) -> tuple[Numeric, Numeric, Numeric]:
    """Body-axis aerodynamic moment about the centre of mass ``(M_x, M_y, M_z)`` in N m
    (eqs. 2.26-2.27)::

        C_pitch = C_m + X_CG C_N
        M_x = 0,   M_y = q S L C_pitch cos(phi),   M_z = -q S L C_pitch sin(phi)

    ``moment_coefficient`` C_m is about the moment reference station;
    ``centre_of_mass_offset`` X_CG = (x_cg - x_ref)/L with stations measured aft from the
    nose, so X_CG > 0 when the c.g. is aft of the reference (``AeroTable.
    centre_of_mass_offset`` computes it). M_y > 0 is nose-up for phi = 0.
    """
    def expression(q: Numeric, normal: Numeric, moment: Numeric, area: Numeric, length: Numeric, offset: Numeric,
                   phi: Numeric) -> tuple[Numeric, Numeric, Numeric]:
        pitch = q * area * length * (moment + offset * normal)
        return 0.0 * pitch, pitch * casadi.cos(phi), -pitch * casadi.sin(phi)

    return _apply_elementwise(expression, dynamic_pressure, normal_coefficient,
                              moment_coefficient, reference_area, reference_length,
                              centre_of_mass_offset, alpha_plane_angle)


def aerodynamic_angles(velocity_x: Numeric, velocity_y: Numeric,
                       velocity_z: Numeric) -> tuple[Numeric, Numeric, Numeric]:
    """Total angle of attack, aerodynamic roll angle and speed from the air-relative
    velocity in body axes: ``alpha_c = atan2(sqrt(v^2 + w^2), u)``, ``phi = atan2(v, w)``,
    ``V = |v_rel|`` (inverse of v_rel = V (cos a, sin a sin phi, sin a cos phi)).

    Not differentiable at zero crossflow (alpha_c = 0); planar problems should use the
    signed pitch-plane angle instead (``coefficients`` is symmetric in alpha).
    """
    def expression(u: Numeric, v: Numeric, w: Numeric) -> tuple[Numeric, Numeric, Numeric]:
        crossflow = casadi.sqrt(v * v + w * w)
        return (casadi.atan2(crossflow, u), casadi.atan2(v, w),
                casadi.sqrt(u * u + v * v + w * w))

    return _apply_elementwise(expression, velocity_x, velocity_y, velocity_z)
