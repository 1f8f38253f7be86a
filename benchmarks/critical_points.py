"""Is `fieldscout.fields.truth` complete and quick enough on real rasters to be the reference?

For each raster (the jacksboro DEM, 344 x 403 nodes, integer-like elevations; and a 512 x 512
GridField sampled from a GP random field), runs `truth` on a 512 x 512 grid and on a 1024 x 1024
one, and prints the time of each (the 1024 run is the same-process reference: its time is the
ratio's denominator), the interior critical points each finds, and how many of the 1024 run's
maxima of persistence >= 5% of the range the 512 run also has (a maximum within 1e-6 of it).

    PYTHONPATH=src python benchmarks/critical_points.py
"""

from __future__ import annotations

import time

from scipy.spatial import cKDTree


def main() -> None:
    from fieldscout.fields import GridField, load, random_field, truth

    rasters = {
        "jacksboro": load("jacksboro"),
        "gp-1020 on 512^2": GridField.from_field(random_field(1020, kind="gp"), 512, 512),
    }
    for name, f in rasters.items():
        runs = {}
        for g in (512, 1024):
            t0 = time.perf_counter()
            t = truth(f, grid=g)
            runs[g] = (time.perf_counter() - t0, t)
        (t5, a), (t10, b) = runs[512], runs[1024]
        inside = lambda t: sum(int((s.refined & ~s.on_edge).sum()) for s in (t.maxima, t.minima)) + len(t.saddles)  # noqa: E731
        sa, sb = a.significant("max"), b.significant("max")
        both = int((cKDTree(sa.xy).query(sb.xy)[0] < 1e-6).sum()) if len(sa) and len(sb) else 0
        print(f"{name}: 512^2 {t5:.1f} s ({t5 / t10:.2f} x the 1024^2 run's {t10:.1f} s); interior "
              f"critical points {inside(a)} vs {inside(b)} ({inside(a) / max(inside(b), 1):.3f}); "
              f"significant maxima {len(sa)} vs {len(sb)}, {both} of the 1024^2 run's in both",
              flush=True)


if __name__ == "__main__":
    main()
