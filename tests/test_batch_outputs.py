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
