"""What a batch's outputs say about it: its record of the vehicle and sensor, and the map and
files of a large batch written block by block within a bounded memory (issue 17 defect 6)."""

from __future__ import annotations

import json
import math

import numpy as np

import fieldscout as fs
from fieldscout.fields import load
from fieldscout.mapping import build_map

HILLS = load("hills")
FOLLOW = fs.FollowIsoline(level=0.5, K1=2, K2=2)
_RING = np.linspace(0, 2 * math.pi, 6, endpoint=False)
STARTS = np.column_stack([1.2 * np.cos(_RING), 1.2 * np.sin(_RING), _RING + math.pi / 2])


def test_a_batch_records_its_vehicle_and_sensor_in_memory_and_in_its_folder(tmp_path):
    vehicle = fs.Unicycle(speed=0.2, max_turn_rate=3.0)
    sensor = fs.PointSensor(rate=40, noise_std=0.004, seed=1)
    speeds = np.linspace(0.15, 0.25, len(STARTS))
    res = fs.simulate_batch(HILLS, FOLLOW, starts=STARTS, vehicle=vehicle, sensor=sensor, speeds=speeds,
                            duration=1.0, record="all", out=tmp_path / "b")  # fmt: skip
    info = json.loads((tmp_path / "b" / "run.json").read_text())["meta"]
    for meta in (res.meta, info, fs.load_batch(tmp_path / "b").meta):
        assert (meta["speed"], meta["max_turn_rate"]) == (0.2, 3.0)
        assert (meta["rate"], meta["noise_std"], meta["dropout"]) == (40, 0.004, 0.0)
        assert meta["domain"] == list(HILLS.bounds.as_tuple())
    # one robot's record carries its own speed; the map knows the sensor's noise from the record
    assert res.trajectory(4).meta["speed"] == speeds[4]
    assert build_map(res).samples.noise_std == 0.004


def _same_trajectory(a, b):
    for name in ("t", "x", "y", "theta", "Y", "received", "f", "phi", "ydot", "omega", "atom"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert (a.reason, a.events, a.meta) == (b.reason, b.events, b.meta)


def test_trajectories_read_block_by_block_equal_each_robots_own(tmp_path):
    # 6 robots in blocks of 4 (one block partly full), every 3rd sample, with events; in memory
    # and streamed
    kw = dict(starts=STARTS, duration=1.5, record=3, block_size=4, sensor=fs.PointSensor(noise_std=0.01, seed=2))
    for res in (fs.simulate_batch(HILLS, FOLLOW, **kw), fs.load_batch(fs.simulate_batch(
            HILLS, FOLLOW, out=tmp_path / "b", **kw) and tmp_path / "b", field=HILLS)):  # fmt: skip
        pairs = list(res.trajectories())
        assert [i for i, _ in pairs] == list(range(len(STARTS)))
        for i, tr in pairs:
            _same_trajectory(tr, res.trajectory(i))
            assert tr.events and tr.t[-1] == res.duration[i]


def test_a_large_batchs_map_is_read_robot_by_robot_and_keeps_a_bounded_sample(monkeypatch):
    import fieldscout.mapping.map as mapmod

    res = fs.simulate_batch(HILLS, FOLLOW, starts=STARTS, duration=4.0, record=2, block_size=4)
    whole = build_map(res)
    total = whole.meta["samples_read"]
    assert len(whole.samples) == int(np.isfinite(np.concatenate([t.Y for _, t in res.trajectories()])).sum())
    monkeypatch.setattr(mapmod, "MAP_SAMPLES", total // 10)
    monkeypatch.setattr(mapmod, "MAP_PATH_POINTS", total // 20)
    thin = build_map(res)
    assert len(thin.samples) <= total // 10 and sum(len(p) for p in thin.paths) <= total // 20 + len(STARTS)
    every = (thin.meta["samples_kept_every"], thin.meta["path_points_every"])
    assert every == (math.ceil(total / (total // 10)), math.ceil(total / (total // 20)))
    # every path still ends where its robot stopped; isolines and extrema come from every sample
    assert [p[-1, 2] for p in thin.paths] == [p[-1, 2] for p in whole.paths]
    assert [(i.level_read, i.closed, len(i.points)) for i in thin.isolines] == \
        [(i.level_read, i.closed, len(i.points)) for i in whole.isolines]  # fmt: skip
    assert whole.isolines


def test_run_outputs_of_a_batch_are_written_block_by_block_and_equal_the_whole(tmp_path, monkeypatch):
    import pandas as pd

    import fieldscout.trajectory.samples as store
    from fieldscout.cli._common import Out
    from fieldscout.cli._output import write_run
    from fieldscout.scenario import report

    res = fs.simulate_batch(HILLS, FOLLOW, starts=STARTS, duration=4.0, record=3, block_size=4,
                            sensor=fs.PointSensor(noise_std=0.002, seed=5))  # fmt: skip
    monkeypatch.setattr(store, "CHUNK_SAMPLES", 150)  # a block read out two robots at a time
    summary = write_run(res, tmp_path, field=HILLS, header={}, out=Out(True, False), pictures=False)
    written = pd.read_parquet(tmp_path / "trajectory.parquet")
    whole = pd.concat([tr.to_pandas().assign(robot=i) for i, tr in res.trajectories()], ignore_index=True)
    for c in ("t", "x", "y", "theta", "Y", "phi", "omega", "atom"):
        np.testing.assert_allclose(written[c], whole[c], rtol=0, atol=1e-12, err_msg=c)
    assert list(written["robot"].unique()) == list(range(len(STARTS)))
    frames = list(report.sample_blocks(res))
    assert [len(np.unique(f["robot"])) for f in frames] == [2, 2, 2] and sum(map(len, frames)) == len(written)
    rows = summary["per_robot"]
    for i, tr in res.trajectories():
        assert (rows[i]["reading_start"], rows[i]["reading_max"]) == (tr.Y[0], np.nanmax(tr.Y))
    assert summary["map"]["isolines_traced"] == len(build_map(res).isolines) > 0
