"""The paper's Table V (Robotic Experiments): shared-sparsity SVM, SESO and NENO, five trials per
(area, object) pair; R0, P_stability [%], P_preference [%]."""

from __future__ import annotations

TABLE_V_PAIRS: tuple[str, ...] = (
    "plate:rack-1",
    "martini:rack-1",
    "bowl:rack-1",
    "plate:rack-3",
    "martini:rack-3",
    "bowl:rack-3",
    "plate:flat",
    "martini:flat",
    "bowl:flat",
    "martini:stemware-holder",
)
"""The ten pairs of Table V, in its order (all among the 27 study pairs)."""

TABLE_V: dict[str, dict[str, tuple[float, float, float]]] = {
    "seso": {
        "plate:rack-1": (1.0, 100, 100),
        "martini:rack-1": (1.0, 100, 100),
        "bowl:rack-1": (1.0, 100, 100),
        "plate:rack-3": (1.0, 100, 100),
        "martini:rack-3": (1.0, 100, 100),
        "bowl:rack-3": (1.0, 80, 80),
        "plate:flat": (1.0, 100, 100),
        "martini:flat": (1.0, 100, 100),
        "bowl:flat": (1.0, 100, 100),
        "martini:stemware-holder": (1.0, 100, 100),
    },
    "neno": {
        "plate:rack-1": (5.8, 100, 60),
        "martini:rack-1": (1.0, 100, 100),
        "bowl:rack-1": (9.4, 100, 80),
        "plate:rack-3": (1.0, 100, 100),
        "martini:rack-3": (1.0, 100, 100),
        "bowl:rack-3": (1.0, 100, 100),
        "plate:flat": (2.0, 100, 100),
        "martini:flat": (1.0, 100, 100),
        "bowl:flat": (1.8, 100, 100),
        "martini:stemware-holder": (1.0, 80, 80),
    },
}
"""model kind -> pair -> (R0, P_stability %, P_preference %), as printed."""

TABLE_V_AVERAGE: dict[str, tuple[float, float, float]] = {"seso": (1.0, 98, 98), "neno": (2.5, 98, 92)}
"""The printed Average row (R0, P_stability %, P_preference %)."""
