"""Sweeps on a LocalCluster of 2 worker processes: the same bits as one `simulate_batch`, resumed
sweeps compute only what is missing, a killed worker costs nothing but time."""

from __future__ import annotations

import json
import os
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import fieldscout as fs
from fieldscout.errors import ScenarioError

distributed = pytest.importorskip("distributed")

EXAMPLE = Path(__file__).parent.parent / "examples" / "hills_isoline_sweep.toml"

MISSION = """
let K1 = 2
follow(level=0.5, K1=K1, K2=2) until left_domain within 20
"""


def sweep_text(*, n=20, per_task=7, duration=8.0, k1=(1.0, 3.0), noise=(0.0, 0.02), seeds=(0,), pack=0):
    return f'''
title = "test sweep"
[field]
name = "hills"
[sensor]
rate = 20
dropout = 0.05
[mission]
text = """{MISSION}"""
[run]
duration = {duration}
starts = {{ kind = "ring", n = {n}, radius = 0.8, center = [0, 0] }}
[sweep]
seed = 5
robots_per_task = {per_task}
min_task_steps = {pack}
[sweep.grid]
K1 = {list(k1)}
sensor.noise_std = {list(noise)}
seed = {list(seeds)}
'''


def load_text(text, tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(text)
    return fs.sweeps.load(path)


@pytest.fixture(scope="module")
def client():
    # compile here first: the workers then load the engine from the numba cache instead of each
    # compiling it at once
    reference({"seed": 0, "K1": 2.0, "sensor.noise_std": 0.01}, n=2, duration=0.5)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c, \
            distributed.Client(c) as cl:  # fmt: skip
        yield cl


def reference(point: dict, *, n, duration, sweep_seed=5):
    """The point's robots in one `simulate_batch` call, built here from the documented rule:
    robot k reads child k of SeedSequence(sweep seed, spawn_key=(point's seed,))."""
    a = 2 * np.pi * np.arange(n) / n
    starts = np.column_stack([0.8 * np.cos(a), 0.8 * np.sin(a), a + np.pi / 2])
    seq = np.random.SeedSequence(sweep_seed, spawn_key=(point["seed"],))
    sensor = fs.PointSensor(rate=20, dropout=0.05, noise_std=point["sensor.noise_std"], seed=seq)
    return fs.simulate_batch(fs.fields.load("hills"), MISSION, starts=starts, sensor=sensor, duration=duration,
                             params={"K1": point["K1"]}, threads=1)  # fmt: skip


def assert_point_equals(robots: pd.DataFrame, ref):
    assert list(robots["robot"]) == list(range(ref.n))
    for col, want in (("x", ref.final[:, 0]), ("y", ref.final[:, 1]), ("theta", ref.final[:, 2]),
                      ("Y_end", ref.last_reading), ("f_end", ref.last_f)):  # fmt: skip
        assert np.array_equal(robots[col].to_numpy(), want, equal_nan=True), col
    assert list(robots["reason"]) == list(ref.reason)


@pytest.fixture(scope="module")
def grid(client, tmp_path_factory):
    """A 2 x 2 sweep (K1 x noise), 20 robots a point in tasks of 7, on the 2 worker processes."""
    tmp = tmp_path_factory.mktemp("grid")
    sw = load_text(sweep_text(), tmp)
    report = fs.sweep(sw, out=tmp / "out", client=client)
    return sw, report, tmp / "out"


def test_sweep_equals_one_batch_bit_for_bit(grid):
    sw, report, out = grid
    assert len(sw.points) == 4 and len(sw.tasks()) == 12  # 20 robots in tasks of 7: 3 a point
    assert report.complete and report.ran == 12
    data = fs.load_sweep(out)
    assert len(data.robots) == 80
    for i, point in enumerate(sw.points):
        rows = data.robots[data.robots["point"] == i]
        assert_point_equals(rows, reference({"seed": 0, **point}, n=20, duration=8.0))
    # noise mattered (else the bits would match trivially across noise levels)
    a, b = (data.robots[data.robots["sensor.noise_std"] == v] for v in (0.0, 0.02))
    assert not np.array_equal(a["x"].to_numpy(), b["x"].to_numpy())
    # readable without fieldscout: a hive-partitioned Parquet dataset, and sweep.json says where things ran
    plain = pd.read_parquet(out / "robots")
    assert len(plain) == 80 and {"point", "K1", "sensor.noise_std", "robot", "path_length"} <= set(plain.columns)
    import dask.dataframe as dd

    lazy = dd.read_parquet(out / "robots").compute(scheduler="sync")
    lazy = lazy.assign(point=lazy["point"].astype(int)).sort_values(["point", "robot"])
    assert sorted(set(lazy["point"])) == [0, 1, 2, 3]
    ours = data.robots.sort_values(["point", "robot"])
    assert np.array_equal(lazy["x"].to_numpy(), ours["x"].to_numpy()) and list(lazy["K1"]) == list(ours["K1"])
    info = json.loads((out / "sweep.json").read_text())
    pids = {t["pid"] for t in info["tasks"].values()}
    assert len(info["tasks"]) == 12 and info["complete"] and os.getpid() not in pids


def test_the_dataset_reads_in_duckdb_as_its_docs_say(grid):
    duckdb = pytest.importorskip("duckdb")
    _, _, out = grid
    got = duckdb.sql(f"SELECT CAST(point AS INTEGER) AS point, robot, x, K1 FROM "
                     f"read_parquet('{out}/robots/*/*.parquet', hive_partitioning = true) "
                     "ORDER BY point, robot").df()  # fmt: skip
    ours = fs.load_sweep(out).robots.sort_values(["point", "robot"])
    assert list(got["point"]) == list(ours["point"].astype(int)) and len(got) == 80
    assert np.array_equal(got["x"].to_numpy(), ours["x"].to_numpy()) and list(got["K1"]) == list(ours["K1"])


def test_interrupted_sweep_reruns_only_missing_partitions(client, tmp_path):
    sw = load_text(sweep_text(n=12, per_task=6, duration=4.0), tmp_path)
    total = len(sw.tasks())
    seen = []

    def stop_after_three(name):
        seen.append(name)
        if len(seen) == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        fs.sweep(sw, out=tmp_path / "out", client=client, on_task=stop_after_three)
    on_disk = sorted(
        p.relative_to(tmp_path / "out" / "robots") for p in (tmp_path / "out" / "robots").rglob("*.parquet")
    )
    assert len(on_disk) == 3
    info = json.loads((tmp_path / "out" / "sweep.json").read_text())
    assert info["runs"][-1]["interrupted"] and not info["complete"]
    again = fs.sweep(sw, out=tmp_path / "out", client=client)
    assert (again.skipped, again.ran, again.complete) == (3, total - 3, True)
    robots = fs.load_sweep(tmp_path / "out").robots
    assert len(robots) == 4 * 12 and not robots.duplicated(["point", "robot"]).any()
    third = fs.sweep(sw, out=tmp_path / "out", client=client)
    assert (third.ran, third.skipped) == (0, total)
    # cut otherwise, part-00000 would be other robots than the file of that name holds
    recut = load_text(sweep_text(n=12, per_task=4, duration=4.0), tmp_path)
    with pytest.raises(fs.errors.ConfigurationError, match=r"partitions of 6 robots.*robots_per_task = 4"):
        fs.sweep(recut, out=tmp_path / "out", client=client)


def test_killed_worker_still_gives_complete_duplicate_free_dataset(client, tmp_path):
    # tasks long enough (~1 s and more) that the kill lands inside one
    sw = load_text(sweep_text(n=1500, per_task=750, duration=40.0, k1=(2.0,), noise=(0.02,), seeds=(0, 1)), tmp_path)
    pids = client.run(os.getpid)
    box = {}

    def run():
        box["report"] = fs.sweep(sw, out=tmp_path / "out", client=client)

    t = threading.Thread(target=run)
    t.start()
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and "killed" not in box:
        busy = {w: keys for w, keys in client.processing().items() if keys}
        if busy:
            worker, keys = next(iter(busy.items()))
            os.kill(pids[worker], signal.SIGKILL)
            box["killed"], box["keys"] = pids[worker], keys
        time.sleep(0.05)
    t.join(timeout=300)
    assert "killed" in box and not t.is_alive()
    report = box["report"]
    assert report.complete and report.ran == 4
    robots = fs.load_sweep(tmp_path / "out").robots
    assert len(robots) == 2 * 1500 and not robots.duplicated(["point", "robot"]).any()
    info = json.loads((tmp_path / "out" / "sweep.json").read_text())
    # a task that was on the killed worker ran to the end elsewhere
    names = {k.split(f"{sw.spec_hash}-", 1)[1].rsplit("+", 1)[0] for k in box["keys"]}  # a group's first task
    assert any(info["tasks"][n]["pid"] != box["killed"] for n in names)
    rows = robots[robots["point"] == 1]
    assert_point_equals(rows, reference({"seed": 1, "K1": 2.0, "sensor.noise_std": 0.02}, n=1500, duration=40.0))


def test_sweep_file_errors_name_the_axis_and_its_line(tmp_path):
    text = sweep_text().replace("sensor.noise_std =", "sensor.noise =")
    with pytest.raises(ScenarioError, match=r"unknown axis 'sensor.noise'.*did you mean 'sensor.noise_std'") as err:
        load_text(text, tmp_path)
    assert err.value.line == text.splitlines().index("sensor.noise = [0.0, 0.02]") + 1
    with pytest.raises(ScenarioError, match=r"unknown axis 'K3'.*let constant of the mission \(K1\)"):
        load_text(sweep_text().replace("K1 = [1.0", "K3 = [1.0"), tmp_path)
    bad = sweep_text(noise=(0.0, -1.0))
    with pytest.raises(ScenarioError, match=r"sweep point 1 .*noise_std") as err:
        load_text(bad, tmp_path)
    assert err.value.line == bad.splitlines().index("sensor.noise_std = [0.0, -1.0]") + 1
    typo = sweep_text().replace("robots_per_task", "robots_per_tsk")
    with pytest.raises(ScenarioError, match=r"unknown key 'robots_per_tsk'.*did you mean 'robots_per_task'"):
        load_text(typo, tmp_path)


def test_failed_task_is_recorded_and_the_sweep_goes_on(client, tmp_path):
    x = np.linspace(-2, 2, 41)
    np.save(tmp_path / "bump.npy", np.exp(-(x[None, :] ** 2 + x[:, None] ** 2) / 2))
    text = sweep_text(n=6, per_task=6, duration=2.0, k1=(2.0,), noise=(0.0,)).replace(
        "seed = [0]", 'field = ["hills", { file = "bump.npy", extent = [-2, 2, -2, 2] }]'
    )
    sw = load_text(text, tmp_path)
    (tmp_path / "bump.npy").rename(tmp_path / "gone.npy")  # as if a worker could not read it
    report = fs.sweep(sw, out=tmp_path / "out", client=client)
    assert report.ran == 1 and list(report.failed) == ["point=00001/part-00000"]
    assert "bump.npy" in report.failed["point=00001/part-00000"] and not report.complete
    data = fs.load_sweep(tmp_path / "out")
    assert set(data.robots["field"]) == {"hills"} and "point=00001-part-00000" in data.failed
    (tmp_path / "gone.npy").rename(tmp_path / "bump.npy")
    again = fs.sweep(sw, out=tmp_path / "out", client=client)
    assert (again.ran, again.skipped, again.complete) == (1, 1, True)
    assert not fs.load_sweep(tmp_path / "out").failed


def test_one_process_and_two_give_the_same_dataset(grid, tmp_path):
    # the grid's sweep again, on one worker thread in this process, its points whole and several
    # to a Dask task: how work is cut and where it runs changes no bit
    sw, _, out2 = grid
    one = load_text(sweep_text(per_task=10, pack=10**9), tmp_path)
    assert len(one.tasks()) == 8 and one.spec_hash == sw.spec_hash
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as c, \
            distributed.Client(c) as cl:  # fmt: skip
        report = fs.sweep(one, out=tmp_path / "out", client=cl)
    info = json.loads((tmp_path / "out" / "sweep.json").read_text())
    assert report.complete and info["runs"][-1]["dask_tasks"] == 4  # two tasks in each
    assert {t["pid"] for t in info["tasks"].values()} == {os.getpid()}
    a, b = fs.load_sweep(out2).robots, fs.load_sweep(tmp_path / "out").robots
    pd.testing.assert_frame_equal(a, b, check_exact=True)


def test_a_sweep_without_a_client_runs_on_its_own_cluster_and_closes_it(tmp_path, capfd):
    # the default: a LocalCluster of worker processes with fieldscout's settings, closed at the end
    psutil = pytest.importorskip("psutil")
    sw = load_text(sweep_text(n=6, per_task=3, duration=2.0, k1=(2.0,), noise=(0.01,), seeds=(0, 1)), tmp_path)
    before = {p.pid for p in psutil.Process().children(recursive=True)}
    # one worker process (one start-up to pay): on a machine of two or more cores not the default
    # (a worker a core), so sweep.json's count shows that `workers` was used
    report = fs.sweep(sw, out=tmp_path / "out", workers=1, progress=True)
    assert report.complete and report.ran == 4
    info = json.loads((tmp_path / "out" / "sweep.json").read_text())
    assert info["runs"][-1]["workers"] == 1 and {"fieldscout", "numba", "dask", "distributed"} <= set(info["versions"])
    assert os.getpid() not in {t["pid"] for t in info["tasks"].values()}
    left = [p for p in psutil.Process().children(recursive=True)  # multiprocessing's resource tracker stays
            if p.pid not in before and p.is_running() and p.status() != psutil.STATUS_ZOMBIE
            and "resource_tracker" not in " ".join(p.cmdline())]  # fmt: skip
    assert not left, [p.cmdline() for p in left]
    assert "tasks 4/4" in capfd.readouterr().err
    robots = fs.load_sweep(tmp_path / "out").robots
    for point, seed in ((0, 0), (1, 1)):
        want = reference({"seed": seed, "K1": 2.0, "sensor.noise_std": 0.01}, n=6, duration=2.0)
        assert_point_equals(robots[robots["point"] == point], want)


def test_pack_groups_small_tasks_and_keeps_every_worker_busy(tmp_path):
    sw = load_text(sweep_text(n=20, per_task=5, duration=1.0), tmp_path)  # 16 tasks of 5 x 20 steps
    tasks = sw.tasks()
    assert {t.agent_steps for t in tasks} == {100}
    groups = fs.sweeps.runner.pack(tasks, 300, workers=1)
    assert [len(g) for g in groups] == [3, 3, 3, 3, 3, 1]
    assert [t for g in groups for t in g] == tasks  # in order, each once
    assert len(fs.sweeps.runner.pack(tasks, 10**6, workers=2)) == 8  # four or more a worker
    assert len(fs.sweeps.runner.pack(tasks, 0, workers=2)) == 16


def test_summary_per_axis_and_picture(grid, tmp_path):
    _, _, out = grid
    data = fs.load_sweep(out)
    r = data.robots
    summary = fs.sweeps.axis_summary(data, "Y_end")
    assert set(summary) == {"K1", "sensor.noise_std", "seed"}
    for axis, table in summary.items():
        for value, row in table.iterrows():
            rows = r[r[axis] == value]  # every robot with that value, whatever the other axes
            assert row["robots"] == len(rows) and row["done"] == (rows["reason"] == "done").mean()
            assert row["median"] == rows["Y_end"].median()
            assert row["q25"] <= row["median"] <= row["q75"]
    assert list(summary["K1"].index) == [1.0, 3.0] and list(summary["K1"]["robots"]) == [40, 40]
    # two varied axes: a heat map of the median per (K1, noise)
    fig = fs.sweeps.plot_sweep(data, "Y_end", tmp_path / "grid.png")
    assert (tmp_path / "grid.png").read_bytes()[:4] == b"\x89PNG"
    shown = fig.axes[0].images[0].get_array()
    want = r.pivot_table(index="sensor.noise_std", columns="K1", values="Y_end", aggfunc="median")
    assert np.array_equal(np.asarray(shown), want.to_numpy())
    # one varied axis (one noise level kept): a line of the median per K1
    one = fs.sweeps.SweepData(folder=out, robots=r[r["sensor.noise_std"] == 0.0], info=data.info)
    line = fs.sweeps.plot_sweep(one, "Y_end").axes[0].lines[0]
    assert np.array_equal(line.get_ydata(), one.robots.groupby("K1")["Y_end"].median().to_numpy())
    with pytest.raises(fs.errors.ConfigurationError, match=r"no numeric column 'Y_ed'.*did you mean 'Y_end'"):
        fs.sweeps.axis_summary(data, "Y_ed")


def test_cli_sweep_on_a_running_scheduler(client, tmp_path):
    from cli_helpers import assert_clean_failure, run

    (tmp_path / "s.toml").write_text(sweep_text(n=6, per_task=6, duration=2.0, noise=(0.0,)))
    res = run("sweep", tmp_path / "s.toml", "--out", tmp_path / "out", "--scheduler", client.scheduler.address,
              "--metric", "Y_end", "--json")  # fmt: skip
    assert res.exit_code == 0, res.output
    got = json.loads(res.stdout)
    assert (got["tasks"], got["ran"], got["robots"], got["picture"]) == (2, 2, 12, True)
    want = fs.sweeps.axis_summary(fs.load_sweep(tmp_path / "out"), "Y_end")["K1"]
    assert [row["median"] for row in got["summary"]["K1"]] == list(want["median"])
    assert (tmp_path / "out" / "sweep.png").is_file()
    again = run("sweep", tmp_path / "s.toml", "--out", tmp_path / "out", "--scheduler", client.scheduler.address)
    assert again.exit_code == 0 and "0 ran, 2 already done" in again.output
    bad = run("sweep", tmp_path / "s.toml", "--out", tmp_path / "out", "--metric", "Y_ed")
    assert_clean_failure(bad, 1, "no numeric column 'Y_ed'", "did you mean 'Y_end'")


def test_isoline_bias_follows_corollary_1(client, tmp_path):
    # docs/sweeps.md's study, smaller: on hills' central bump the isoline law settles below the
    # level it follows, by ~v^2/(K1 r*) (Corollary 1): the offset shrinks as K1 grows
    from fieldscout.fields.radial import Gaussian, Radial

    text = (EXAMPLE.read_text().replace("n = 48", "n = 12").replace("K1 = [1, 2, 4, 8, 16]", "K1 = [1, 4, 16]")
            .replace("sensor.noise_std = [0, 0.005, 0.01]", "sensor.noise_std = [0.005]"))  # fmt: skip
    sw = load_text(text, tmp_path)
    assert fs.sweep(sw, out=tmp_path / "out", client=client).complete
    r = fs.load_sweep(tmp_path / "out").robots
    offset = (r["f_end"] - 0.85).groupby(r["K1"]).median()
    bump = Radial(Gaussian())
    for k1, got in offset.items():
        rs = fs.theory.isoline_equilibrium_radius(bump, 0.85, k1, 0.25)
        want = np.exp(-(rs**2) / 2) - 0.85
        assert got < 0 and abs(got - want) <= 0.3 * abs(want) + 0.002, (k1, got, want)
    assert offset[1.0] < offset[4.0] < offset[16.0] and offset[1.0] / offset[16.0] > 5


POINTS = '''
title = "points"
[field]
name = "hills"
[sensor]
rate = 20
noise_std = 0.01
[mission]
text = """{mission}"""
[run]
duration = 3.0
[sweep]
seed = 2
samples = 7
[[sweep.points]]
K1 = 1.5
vehicle.speed = 0.5
starts = [[0.8, 0.0, 1.5708], [0.0, 0.9, 3.1416]]
[[sweep.points]]
K1 = 3.0
vehicle.speed = 1.0
starts = {{ kind = "ring", n = 3, radius = 0.7, center = [0, 0] }}
'''


def test_points_list_with_speed_and_starts_axes_and_samples(client, tmp_path):
    sw = load_text(POINTS.format(mission=MISSION), tmp_path)
    assert [len(sw.scenario(i).starts) for i in range(2)] == [2, 3]
    assert fs.sweep(sw, out=tmp_path / "out", client=client).complete
    data = fs.load_sweep(tmp_path / "out")
    r = data.robots
    assert list(r["starts"]) == [0, 0, 1, 1, 1] and list(r["vehicle.speed"]) == [0.5, 0.5, 1.0, 1.0, 1.0]
    assert np.array_equal(r["speed"], r["vehicle.speed"]) and np.array_equal(r["x0"][:2], [0.8, 0.0])
    for i in range(2):
        sc = sw.scenario(i)
        seq = np.random.SeedSequence(2, spawn_key=(0,))
        # TOML drops the newline after the opening quotes: the same text, as the file's lines number it
        ref = fs.simulate_batch(sc.field, MISSION.lstrip("\n"), starts=sc.starts, vehicle=sc.vehicle, duration=3.0,
                                record=7, sensor=fs.PointSensor(rate=20, noise_std=0.01, seed=seq),
                                params={"K1": sw.points[i]["K1"]}, threads=1)  # fmt: skip
        got = data.samples(point=i)
        for k in range(ref.n):
            mine = got[got["robot"] == k].drop(columns=["robot", "point"]).reset_index(drop=True)
            pd.testing.assert_frame_equal(mine, ref.trajectory(k).to_pandas(), check_exact=True, check_dtype=False)
    with pytest.raises(ScenarioError, match=r"sweep.points\[1\] gives .*every point gives the same axes"):
        load_text(POINTS.format(mission=MISSION).replace("vehicle.speed = 1.0\n", ""), tmp_path)
