"""Physical constants, each with its source. SI units throughout."""

#: Standard gravity used in the definition of specific impulse, m/s^2 (CGPM 1901; ISO 80000-3).
G0 = 9.80665

#: WGS-84 defining parameters (NIMA TR8350.2, 3rd ed., 2000, Table 3.1 and 3.3).
WGS84_EQUATORIAL_RADIUS = 6378137.0          # m
WGS84_INVERSE_FLATTENING = 298.257223563     # -
WGS84_FLATTENING = 1.0 / WGS84_INVERSE_FLATTENING
WGS84_MU = 3.986004418e14                    # m^3/s^2 (GM including the atmosphere)
WGS84_ROTATION_RATE = 7.292115e-5            # rad/s
#: Second zonal harmonic, unnormalised (NIMA TR8350.2 Table 3.3: C20 = -4.84166774985e-4 normalised;
#: J2 = -sqrt(5) C20).
WGS84_J2 = 1.08262998905e-3

#: Mean Earth radius used by the thesis's spherical model (IUGG mean radius R1), m.
MEAN_EARTH_RADIUS = 6371008.8

#: Universal gas constant and sea-level molar mass of air, U.S. Standard Atmosphere 1976
#: (NOAA-S/T 76-1562, Table 2 / eq. 1).
US76_GAS_CONSTANT = 8.31432e3     # N m / (kmol K)
US76_SEA_LEVEL_MOLAR_MASS = 28.9644  # kg / kmol
US76_GAMMA = 1.40
