"""The analysis at the largest gain and the longest delay the limits allow.

Run:  .venv/bin/python benchmarks/bench_long_delay.py

``stability --g 1e8 --tau 100`` has 50 054 roots with Re s > 0; the spectral check finds
and merges about 13 000 of them. The merge of new roots into the known ones is measured
against the pairwise comparison that defines it (quadratic), in the same run. Figures, not
assertions.
"""

from __future__ import annotations

import time

import numpy as np


def _merge_by_definition(roots, extra, tol):
    roots = list(roots)
    for q in extra:
        if not any(abs(q - p) <= tol * max(1.0, abs(p)) for p in roots):
            roots.append(q)
    return roots


def main() -> None:
    from tdsuspension import VehicleModel
    from tdsuspension.stability import analyze_stability
    from tdsuspension.stability.spectrum import _merge

    _merge(np.zeros(1, dtype=complex), np.zeros(1), np.ones(1, dtype=complex), np.zeros(1), 1e-8)  # imports
    for n in (1000, 4000):
        roots = 0.1 + 1j * np.arange(float(n))
        t0 = time.perf_counter()
        _merge(roots[::2], np.zeros(n // 2), roots, np.zeros(n), 1e-8)
        fast = time.perf_counter() - t0
        t0 = time.perf_counter()
        _merge_by_definition(roots[::2], roots, 1e-8)
        slow = time.perf_counter() - t0
        print(f"merge {n // 2} known + {n} new roots: {fast * 1e3:.1f} ms (k-d tree), "
              f"{slow * 1e3:.0f} ms pairwise, ratio {slow / fast:.0f}")
    model = VehicleModel().with_feedback(g=1e8, tau=100.0)
    t0 = time.perf_counter()
    result = analyze_stability(model)
    print(f"analyze_stability(g = 1e8 N/m, tau = 100 s): {time.perf_counter() - t0:.1f} s, "
          f"{result.to_dict()['unstable_roots_at_tau']} unstable roots (exact)")


if __name__ == "__main__":
    main()
