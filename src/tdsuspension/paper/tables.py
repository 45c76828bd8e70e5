"""The RMS values the paper prints in its Tables 3 (harmonic road) and 4 (random road).

Shown beside our comparisons of its model on its roads (``paper_table`` of
:meth:`tdsuspension.comparison.Comparison.to_dict`, the report's Section 5); the peaks of
its Sections 5.1 and 5.3 are :data:`tdsuspension.paper.report.comparisons.PAPER_PEAKS`.
"""

from __future__ import annotations

__all__ = ["PAPER_TABLES"]

#: The paper's Table 3 (harmonic) and Table 4 (random): RMS per controller and the printed
#: improvements of the delayed feedback, percent. Its Table 3 includes the start-up
#: transient; neither window is stated.
PAPER_TABLES: dict[str, dict[str, dict[str, float]]] = {
    "paper-harmonic": {
        "passive": {"passenger_acceleration": 3.1906, "body_acceleration": 2.4710,
                    "suspension_deflection": 0.0561, "tire_dynamic_load": 1093.1},
        "backstepping": {"passenger_acceleration": 1.7677, "body_acceleration": 2.3319,
                         "suspension_deflection": 0.0437, "tire_dynamic_load": 792.6011},
        "delay": {"passenger_acceleration": 0.3057, "body_acceleration": 0.3935,
                  "suspension_deflection": 0.0378, "tire_dynamic_load": 156.1892},
        "delay_vs_passive_percent": {"passenger_acceleration": 90.42, "body_acceleration": 84.08,
                                     "suspension_deflection": 32.62, "tire_dynamic_load": 85.57},
        "delay_vs_backstepping_percent": {"passenger_acceleration": 82.71, "body_acceleration": 83.13,
                                          "suspension_deflection": 13.50, "tire_dynamic_load": 80.29},
    },
    "paper-random": {
        "passive": {"passenger_acceleration": 0.2181, "body_acceleration": 0.2812,
                    "suspension_deflection": 0.00325, "tire_dynamic_load": 112.50},
        "backstepping": {"passenger_acceleration": 0.1768, "body_acceleration": 0.2072,
                         "suspension_deflection": 0.00360, "tire_dynamic_load": 68.18},
        "delay": {"passenger_acceleration": 0.1527, "body_acceleration": 0.1484,
                  "suspension_deflection": 0.00687, "tire_dynamic_load": 67.21},
        "delay_vs_passive_percent": {"passenger_acceleration": 29.99, "body_acceleration": 47.23,
                                     "suspension_deflection": -111.38, "tire_dynamic_load": 40.26},
        "delay_vs_backstepping_percent": {"passenger_acceleration": 13.63, "body_acceleration": 28.38,
                                          "suspension_deflection": -90.83, "tire_dynamic_load": 1.42},
    },
}

