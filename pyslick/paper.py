"""Numbers quoted from the paper (Fraga Filho), for comparison only: never used as results.

Table 2 gives the slick diameter at the end of the gravity-inertial phase by SPH and by
Fay's law; Table 3 the CPU time of each run (Intel i5-2450M, sequential Fortran).
"""

from __future__ import annotations

#: CR -> (D_SPH, D_Fay, D_Fay - D_SPH), in m (Table 2).
TABLE2 = {
    0.70: (2.2583, 3.0971, 0.8388),
    0.80: (2.2703, 3.0971, 0.8268),
    0.90: (2.9824, 3.0971, 0.1147),
    0.92: (3.0980, 3.0971, -0.0009),
}

#: CR -> CPU time in s (Table 3: 6 h 5 min 6 s, 5 h 46 min 19 s, 5 h 44 min 4 s,
#: 5 h 43 min 31 s).
TABLE3 = {
    0.70: 6 * 3600 + 5 * 60 + 6,
    0.80: 5 * 3600 + 46 * 60 + 19,
    0.90: 5 * 3600 + 44 * 60 + 4,
    0.92: 5 * 3600 + 43 * 60 + 31,
}

#: s, the paper's t_f (Eq. 10 for its column: 1 m of oil 850 kg/m3 on water 1000 kg/m3).
PHASE_END_TIME = 0.8244

#: The paper's scene: its column and fluids, as case values.
SCENE = {"column_height": 1.0, "column_width": 1.0, "oil_density": 850.0,
         "water_density": 1000.0, "gravity": 9.81}


def is_paper_scene(result) -> bool:
    """Whether a result (pyslick.Result) is of the paper's scene: the rigid plane with the
    paper's column and fluids, whose quoted numbers it may be set beside."""
    values = result.summary.get("case_values", {})
    return result.scene == "rigid plane" and all(
        abs(float(values.get(name, float("nan"))) - value) <= 1e-9 * value
        for name, value in SCENE.items())


#: The restitution coefficients the paper ran.
RESTITUTIONS = tuple(TABLE2)

FAY_NOTE = (
    "The paper's Fay diameter, 3.0971 m, does not follow from its stated inputs: for its "
    "cylinder (1 m high, 1 m across: V = pi/4 m3), Delta = 0.15 and t_f = "
    f"{PHASE_END_TIME} s, Eq. 8 "
    "gives {fay:.4f} m; 3.0971 m needs V h0 = 3.405 m4. The project's columns are computed; "
    "the paper's are quoted."
)


def hours_minutes_seconds(seconds: float) -> str:
    """'5 h 43 min 31 s' for 20611 s."""
    whole = int(round(seconds))
    return f"{whole // 3600} h {whole % 3600 // 60} min {whole % 60} s"


def project_fay_diameter() -> float:
    """Eq. 8 at t_f (Eq. 10) for the paper's stated inputs, as this project computes it, m."""
    from . import fay

    t_f = fay.phase_end_time(1.0, 850.0, 1000.0)
    return float(fay.gravity_inertial_diameter(t_f, fay.cylinder_volume(1.0, 1.0), 850.0, 1000.0))
