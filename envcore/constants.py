"""Physical and geodetic constants, each with its source.

SI units throughout.
"""
from __future__ import annotations

import math

# --- WGS84 (NIMA TR8350.2, 3rd ed., 2000, tables 3.1 and 3.2) -------------------------------
WGS84_A_M = 6378137.0                       # semi-major axis
WGS84_INV_F = 298.257223563                 # inverse flattening
WGS84_F = 1.0 / WGS84_INV_F
WGS84_B_M = WGS84_A_M * (1.0 - WGS84_F)     # semi-minor axis, 6356752.314245 m
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)        # first eccentricity squared, 6.69437999014e-3
WGS84_GM_M3_S2 = 3.986004418e14             # Earth's gravitational constant (incl. atmosphere)
WGS84_OMEGA_RAD_S = 7.292115e-5             # nominal mean angular velocity of the Earth

# --- GRS80 (Moritz, Geodetic Reference System 1980, Bull. Géod. 54, 1980) --------------------
GRS80_A_M = 6378137.0
GRS80_INV_F = 298.257222101

# --- Normal gravity on the WGS84 ellipsoid (NIMA TR8350.2 eq. 4-1, table 3.4) ----------------
WGS84_GAMMA_EQUATOR_M_S2 = 9.7803253359
WGS84_GAMMA_POLE_M_S2 = 9.8321849378

# --- EGM96 (Lemoine et al., NASA/TP-1998-206861) ---------------------------------------------
EGM96_GM_M3_S2 = 3.986004415e14
EGM96_A_M = 6378136.3
EGM96_C20_NORMALIZED = -4.84165371736e-4    # fully normalised C(2,0)
# Fully normalised zonal coefficients C(n,0), n = 3..6 (EGM96 coefficient file egm96_to360,
# tide free); J_n = -sqrt(2n+1) C(n,0) (Heiskanen & Moritz 1967, eq. 1-82).
EGM96_C30_NORMALIZED = 0.957254173792e-6
EGM96_C40_NORMALIZED = 0.539873863789e-6
EGM96_C50_NORMALIZED = 0.685323475630e-7
EGM96_C60_NORMALIZED = -0.149957994714e-6

# --- Earth rotation (IERS Conventions 2010, eq. 5.15) ----------------------------------------
# ERA(Tu) = 2 pi (0.7790572732640 + 1.00273781191135448 Tu), Tu = JD_UT1 - 2451545.0
ERA_AT_J2000_TURNS = 0.7790572732640
ERA_RATE_TURNS_PER_UT1_DAY = 1.00273781191135448
# the rate's fractional part, kept apart as ERFA era00 does (the whole turn per day drops out)
ERA_RATE_MINUS_ONE_TURNS_PER_UT1_DAY = 0.00273781191135448
# 7.292115146706979e-5
EARTH_ROTATION_RATE_RAD_S = 2.0 * math.pi * ERA_RATE_TURNS_PER_UT1_DAY / 86400.0

# --- Astronomical (IAU 2012 Resolution B2; IAU 2015 Resolution B3; DE405 header) -------------
AU_M = 149597870700.0                       # astronomical unit, exact (IAU 2012 B2)
GM_SUN_M3_S2 = 1.32712440018e20             # DE405 (Standish 1998): GMS = 1.32712440018e20
GM_MOON_M3_S2 = 4.9028e12                   # DE405: GM_earth / EMRAT(81.30056) = 4.902800e12
R_SUN_M = 6.957e8                           # nominal solar radius (IAU 2015 B3)
R_MOON_M = 1737400.0                        # mean lunar radius (IAU WG on cartographic coordinates)

# --- Time (IAU 1991 Resolution A4; IERS Conventions 2010 ch. 10) -----------------------------
TT_MINUS_TAI_S = 32.184
J2000_JD = 2451545.0                        # 2000-01-01T12:00:00 TT
MJD_OFFSET = 2400000.5
SECONDS_PER_DAY = 86400.0

# --- Solar radiation (Montenbruck & Gill 2000, sec. 3.4) -------------------------------------
SOLAR_PRESSURE_1AU_N_M2 = 4.56e-6           # P_sun at 1 AU

# --- Thermodynamics (U.S. Standard Atmosphere 1976, NOAA-S/T 76-1562, table 2) ---------------
R_STAR_J_KMOL_K = 8314.32                   # universal gas constant as defined in US76
M0_KG_KMOL = 28.9644                        # sea-level mean molar mass of air
G0_M_S2 = 9.80665                           # standard gravity
GAMMA_AIR = 1.4                             # ratio of specific heats
R_AIR_J_KG_K = R_STAR_J_KMOL_K / M0_KG_KMOL  # 287.0531...
BOLTZMANN_US76_J_K = 1.380622e-23           # Boltzmann constant as defined in US76
AVOGADRO_US76_PER_KMOL = 6.022169e26        # Avogadro constant as defined in US76 (per kmol)
R0_US76_M = 6356766.0                       # US76 effective Earth radius for geopotential height
P0_PA = 101325.0                            # standard sea-level pressure (US76, ICAO)
T0_K = 288.15                               # standard sea-level temperature (US76, ICAO)

# --- Fundamental (SI 2019 exact values; CODATA 2018) ------------------------------------------
BOLTZMANN_J_K = 1.380649e-23                # exact
AVOGADRO_PER_MOL = 6.02214076e23            # exact
AMU_KG = 1.66053906660e-27                  # unified atomic mass unit (CODATA 2018)

# --- Conversions ------------------------------------------------------------------------------
ARCSEC_RAD = math.pi / (180.0 * 3600.0)
DEG_RAD = math.pi / 180.0
FT_M = 0.3048                               # international foot, exact
