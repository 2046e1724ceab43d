"""Unit conversions and JSBSim's own constants (JSBSim 1.3.3 source, cited per line).

Conversions between SI and JSBSim's English units use the exact definitions (international
foot and pound, NIST SP 811 appendix B); JSBSim's internal constants are copied from its source so
that the adapter can reproduce what JSBSim computes.
"""
from __future__ import annotations

# --- exact SI definitions (NIST SP 811, 2008, B.8) -------------------------------------------
FT_M = 0.3048                                    # international foot, exact
LBM_KG = 0.45359237                              # pound mass, exact
G0_M_S2 = 9.80665                                # standard gravity, exact (defines lbf)
LBF_N = LBM_KG * G0_M_S2                         # 4.4482216152605 N
SLUG_KG = LBF_N / FT_M                           # 14.593902937206 kg (lbf s^2 / ft)
PSF_PA = LBF_N / FT_M ** 2                       # 47.880258980336 Pa
SLUG_FT3_KG_M3 = SLUG_KG / FT_M ** 3             # 515.3788183932 kg/m^3
RANKINE_PER_KELVIN = 1.8                         # exact

# --- JSBSim 1.3.3 constants ----------------------------------------------------------------
# FGAtmosphere: Rstar = 8.31432 * kgtoslug / KelvinToRankine(fttom^2), Mair = 28.9645 *
# kgtoslug / 1000, Reng = Rstar / Mair; sound speed = sqrt(SHRatio * Reng * T), SHRatio = 1.4.
JSB_RENG = 8314.32 / 28.9645 / (RANKINE_PER_KELVIN * FT_M ** 2)   # 1716.5571582 ft lbf/(slug R)
JSB_GAMMA = 1.4
# FGInertial constructor (Earth defaults; "WGS84 value" in the source).
JSB_GM_FT3_S2 = 14.0764417572e15
JSB_J2 = 1.08262982e-3
JSB_A_FT = 20925646.32546
JSB_B_FT = 20855486.5951
JSB_OMEGA_RAD_S = 7.292115e-5                    # constant Earth rotation rate

# The same constants in SI (what an environment must be given to reproduce JSBSim's gravity).
JSB_GM_M3_S2 = JSB_GM_FT3_S2 * FT_M ** 3         # 3.98600441800e14 (to ~1e-12)
JSB_A_M = JSB_A_FT * FT_M                        # 6378137.0
