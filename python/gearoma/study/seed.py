"""Published numbers of the seed paper (Mbarek et al., "Operational modal analysis using order-based analysis in a
two-stage planetary gear with mechanical power recirculation"), kept verbatim for side-by-side comparison."""

from __future__ import annotations

import numpy as np

#: Loads of Table 5, N·m.
LOADS = (200.0, 400.0, 600.0, 800.0)

# Table 5, per load: (numerical frequency Hz or nan, experimental frequency Hz, error %, damping %), modes 1–14.
# Mode 10 has no numerical counterpart in the paper.
_nan = float("nan")
TABLE5 = {
    200.0: [
        (66, 72, 8.3, 3.2),
        (115, 125, 8, 3.6),
        (150, 159, 5.66, 3.3),
        (184, 191, 3.6, 3.7),
        (243, 250, 2.8, 3),
        (285, 294, 3.06, 3.41),
        (317, 325, 2.46, 3.13),
        (351, 354, 0.84, 3.5),
        (366, 375, 2.4, 3.76),
        (_nan, 383, _nan, 2.9),
        (399, 404, 1.23, 3.7),
        (435, 441, 1.36, 3.29),
        (466, 471, 1.06, 3.15),
        (514, 521, 1.34, 3.41),
    ],
    400.0: [
        (67, 73, 8.21, 4.75),
        (117, 130, 10.0, 4.62),
        (152, 167, 8.98, 4.33),
        (185, 195, 5.12, 4.4),
        (246, 252, 2.38, 4.57),
        (287, 297, 3.36, 4.06),
        (317, 325, 2.46, 4.02),
        (352, 357, 1.40, 4.86),
        (368, 377, 2.38, 4.88),
        (_nan, 385, _nan, 3.3),
        (400, 407, 1.71, 4.67),
        (437, 443, 1.35, 4.29),
        (469, 473, 0.84, 4.15),
        (515, 530, 2.83, 4.41),
    ],
    600.0: [
        (67, 77, 12.9, 5.45),
        (118, 131, 9.92, 5.62),
        (155, 167, 7.18, 5.33),
        (187, 196, 4.59, 5.97),
        (249, 252, 1.19, 5.12),
        (289, 299, 3.34, 5.86),
        (319, 326, 2.14, 5.49),
        (353, 360, 1.94, 5.14),
        (369, 379, 2.63, 5.32),
        (_nan, 388, _nan, 3.8),
        (402, 410, 1.95, 5.11),
        (439, 445, 1.34, 5.29),
        (471, 477, 1.25, 5.15),
        (518, 534, 2.99, 5.41),
    ],
    800.0: [
        (67, 78, 14.1, 6.92),
        (120, 135, 11.1, 6.95),
        (158, 169, 6.50, 6.82),
        (190, 199, 4.52, 6.14),
        (250, 255, 1.96, 6.86),
        (292, 302, 3.31, 6.44),
        (322, 329, 2.12, 6.05),
        (355, 362, 1.93, 6.64),
        (372, 380, 2.10, 6.97),
        (_nan, 390, _nan, 4.3),
        (405, 413, 1.93, 6.39),
        (441, 447, 1.34, 6.29),
        (473, 479, 1.25, 6.15),
        (522, 535, 2.42, 6.41),
    ],
}


def table5(load: float) -> np.ndarray:
    """Seed Table 5 at `load` [N·m] as an array (14, 4): numerical Hz, experimental Hz, error %, damping %."""
    key = float(load)
    if key not in TABLE5:
        raise ValueError(f"load: the seed's Table 5 has loads {list(LOADS)} N·m, not {load}")
    return np.array(TABLE5[key], dtype=float)


def mean_damping(load: float) -> float:
    """Mean of the identified damping of Table 5 at `load`, as a ratio (docs/model.md §3.5 fits Rayleigh to it)."""
    return float(np.mean(table5(load)[:, 3])) / 100.0
