"""The US customary units of NASA/TM-2015-218675 in SI: the one place they are converted."""

import math

FOOT = 0.3048                                  # m (exact)
POUND_FORCE = 4.4482216152605                  # N (exact)
SLUG = POUND_FORCE / FOOT                      # kg (= 14.5939 kg)
SLUG_FT2 = SLUG * FOOT ** 2                    # kg m^2
DEGREE = math.pi / 180.0                       # rad
