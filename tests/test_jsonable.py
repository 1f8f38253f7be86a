"""`fieldscout._jsonable.jsonable`: the one conversion of results to plain JSON data."""

from __future__ import annotations

import json
import math

import numpy as np

from fieldscout._jsonable import jsonable


class Thing:
    def __str__(self) -> str:
        return "a thing"


def test_numpy_values_tuples_and_keys_become_plain_json():
    out = jsonable({1: (np.float64(0.5), np.int32(2)), "a": np.array([[1, 2], [3, 4]]), "b": np.bool_(True)})
    assert out == {"1": [0.5, 2], "a": [[1, 2], [3, 4]], "b": True}
    assert type(out["1"][1]) is int and type(out["b"]) is bool
    json.dumps(out, allow_nan=False)


def test_non_finite_numbers_become_null_at_any_depth():
    out = jsonable({"x": [math.nan, {"y": np.float32("inf")}], "z": np.array([1.0, -np.inf])})
    assert out == {"x": [None, {"y": None}], "z": [1.0, None]}


def test_other_objects_are_kept_or_given_to_default():
    t = Thing()
    assert jsonable({"t": t})["t"] is t
    assert jsonable({"t": [t]}, default=str) == {"t": ["a thing"]}
    described = jsonable({"t": t}, default=lambda o: {"name": str(o), "nan": math.nan})
    assert described == {"t": {"name": "a thing", "nan": None}}


def test_map_features_describe_themselves_through_jsonable():
    from fieldscout.mapping import Extremum, MappedIsoline

    a = np.linspace(0, 2 * np.pi, 50, endpoint=False)
    iso = MappedIsoline(np.column_stack([np.cos(a), np.sin(a)]), level=math.nan, level_read=np.float64(0.5),
                        level_std=0.01, closed=True, t0=0.0, t1=np.float32(3.0), run=np.int64(2), samples=(3, 53))
    props = iso.properties()
    assert props["level"] is None and props["level_read"] == 0.5 and props["samples"] == [3, 53]
    assert props["length"] == float(iso.length) and type(props["run"]) is int and type(props["t1"]) is float
    top = Extremum(0.0, 0.0, "max", 1.0, 0.01, 0.1)  # no ring fitted: its radius, residual and time are NaN
    props = top.properties()
    assert props["ring_radius"] is None and props["t"] is None and props["value"] == 1.0
    json.dumps([iso.properties(), top.properties()], allow_nan=False)
