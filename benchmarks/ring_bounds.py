"""Do ring claims hold their own bound? Ascents from many seeded starts on `hills`, each stopped
by ``stalled(window=4)`` (the hills_peaks example's mission), mapped; for each claimed maximum
the distance to the nearest true maximum (`mapping.critical_points`) against its
``radius_bound``. Prints the number of claims, how many are converged, how many lie outside
their bound (and those claims), and the median bound.

    PYTHONPATH=src python benchmarks/ring_bounds.py --starts 300 --seed 0
"""

from __future__ import annotations

import argparse
import math

import numpy as np


def main() -> None:
    import fieldscout as fs
    from fieldscout.mapping import build_map, critical_points

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--starts", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    h = fs.fields.load("hills")
    tops = [(x, y) for x, y, kind, *_ in critical_points(h) if kind == "max"]
    rng = np.random.default_rng(args.seed)
    n = args.starts
    starts = np.column_stack([rng.uniform(-5, 5, n), rng.uniform(-5, 5, n), rng.uniform(-math.pi, math.pi, n)])
    res = fs.simulate_batch(h, "ascend(K1=2, K2=20) until stalled(window=4) or left_domain within 300",
                            starts=starts, vehicle=fs.Unicycle(speed=0.25), sensor=fs.PointSensor(rate=20),
                            duration=120, record=2)  # fmt: skip
    claims = [e for e in build_map(res, domain=h.bounds).extrema if e.kind == "max"]
    err = [min(math.hypot(e.x - x, e.y - y) for x, y in tops) for e in claims]
    out = [(d, e) for d, e in zip(err, claims, strict=True) if d > e.radius_bound]
    print(f"claims {len(claims)}, converged {sum(e.converged for e in claims)}, "
          f"outside their bound {len(out)}, median bound {np.median([e.radius_bound for e in claims]):.4f}")
    for d, e in out:
        print(f"  run {e.run}: {d:.4f} from the nearest top, bound {e.radius_bound:.4f}, "
              f"converged {e.converged}, sigma {e.sigma:.4f}")


if __name__ == "__main__":
    main()
