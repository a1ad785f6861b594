"""MODEL.md §7 reference values (Table 1 data, n = 1, nonlinear, mirrored deceleration)."""

# (h, dtau, smallest feasible?, A_1..A_5 [m/s²], Ψ [mm], T [s])
TABLE2 = [
    (0.025, 0.24, False, [0.6544, -0.4807, 0.8958, -0.4412, 0.6218], 3.53, 3.19),
    (0.025, 0.30, False, [0.2656, 0.1149, 0.2421, 0.1283, 0.2491], 1.71, 3.49),
    (0.025, 0.35, False, [0.1531, 0.1904, 0.1760, 0.1954, 0.1421], 0.97, 3.74),
]
TABLE3 = [
    (0.025, 0.24, True, [0.6544, -0.4807, 0.8958, -0.4412, 0.6218], 3.53, 3.19),
    (0.05, 0.21, True, [0.7512, -0.0857, 0.0777, -0.0172, 0.7027], 1.29, 3.04),
    (0.15, 0.20, True, [0.7846, 0.1289, -0.3493, 0.1993, 0.7365], 0.23, 2.99),
    (0.20, 0.20, True, [0.7782, 0.0937, -0.2642, 0.1587, 0.7335], 0.25, 2.99),
]
AMPLITUDE_TOL = 1e-4  # m/s²
PSI_REL_TOL = 0.05
T_TOL = 0.01  # s
TORB_T = 2.33  # s (d/v_f + v_f/a_max = 2.333 s)


ROWS = TABLE2 + TABLE3


def row_id(row):
    h, dtau, smallest, *_ = row
    return f"hW={h / 0.25:.1f}-dtau={'smallest' if smallest else dtau}"


ROW_IDS = [row_id(r) for r in ROWS]
