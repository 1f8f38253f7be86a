"""`simulate_batch`: N robots, exactly the semantics of `simulate`, near the CPU limit.

Robots run in blocks (``block_size``). One compiled call (``_batch_kernel.run_periods``) runs
periods of a block: field values for the whole block, then sensor, mission, stop rules and
recording robot by robot, then the arc steps of the whole block. Gaussian fields are evaluated
inside the kernel, so a call runs up to `PERIODS_PER_CALL` periods; other fields are evaluated
between periods (a compiled `BlockKernel`, or ``Field.value`` as the fallback), one period a
call. Blocks are independent, so ``threads`` workers take blocks from a queue (the compiled
code releases the GIL).
"""

from __future__ import annotations

import math
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from ..defaults import default_rate
from ..errors import ConfigurationError, RunInterrupted
from ..estimators import BackwardDifference, Estimator
from ..fields import Box, Field
from ..fields.kernels import numpy_kernel
from ..mdl import as_plan, compile_plan
from ..mdl import program as st
from ..mdl.executive import ERROR_TEXT
from ..sensor import PointSensor
from ..trajectory.batch import NOT_RUN, BatchResult, final_table
from ..trajectory.samples import _MemorySamples, _ParquetSamples
from ..vehicle import Unicycle, sin_cos
from . import _batch_kernel as bk
from ._args import _check_common, check_out, check_starts, resolve_robot, resolve_steps
from ._batch_args import RECORD_MODES, _as_array, _record_every, _robot_ids, _seed_sequences, _threads
from ._batch_io import (
    Progress,
    draw_noise,
    events_frame,
    interrupted_message,
    prepare_out,
    read_events,
    write_json_atomic,
    write_table_atomic,
)
from ._batch_record import MemoryBudget, SampleBuffer, block_outcome
from .single import _frame_meta

__all__ = ["simulate_batch", "RECORD_MODES"]

#: steps of noise drawn at a time per robot (bounds memory for long noisy runs)
NOISE_CHUNK = 512
#: periods per compiled call when the field is evaluated in the kernel (Gaussian fields): the
#: call returns to Python (and takes the GIL) only this often
PERIODS_PER_CALL = 128


def simulate_batch(
    field: Field,
    mission,
    *,
    starts,
    vehicle: Unicycle | None = None,
    sensor: PointSensor | None = None,
    duration: float = 60.0,
    estimator: Estimator | None = None,
    domain: Box | tuple[float, float, float, float] | None = None,
    params: dict | None = None,
    speeds=None,
    seeds=None,
    ids=None,
    record="final",
    threads: int | None = None,
    block_size: int = 1024,
    out=None,
    on_exit: str = "stop",
    on_no_data: str = "stop",
    progress: bool = False,
) -> BatchResult:
    """Run ``mission`` for N robots at once, robot by robot the same as `simulate`.

    Parameters
    ----------
    starts
        ``(N, 3)`` array of ``(x, y, theta)``.
    vehicle, sensor
        As in `simulate`: by default made for the domain's size (`fieldscout.defaults`; with
        ``speeds`` given, the default rate is the one for the fastest robot).
    params
        Per-robot values of the mission's ``let`` constants: ``{name: number or (N,) array}``.
        A primitive given as the mission has lets ``level``, ``K1``, ``K2``.
    speeds, seeds
        Per-robot vehicle speed and sensor seed (arrays of N). Without ``seeds`` the robot with
        id ``k`` uses the k-th child of the sensor's seed sequence (``BatchResult.sensor_seed``).
    ids
        Robot ids: N distinct non-negative integers (default ``0 .. N-1``). A robot's default
        seed depends on its id, not on its place in the batch, so the same robots split into
        several batches (each given their ids) read the same noise and give the same results.
    record
        ``"final"`` (final states only), ``"events"`` (and the mission events), ``"all"``
        (every sample) or ``k`` (every k-th sample, plus each robot's last).
    threads
        Worker threads (default: all cores). ``block_size`` robots per work item.
    out
        A folder to stream results to (Parquet, one file set per block; see `load_batch`). It
        must be new, empty or a previous batch folder (whose files are replaced); each file is
        written under a temporary name and renamed when whole, so a run killed at any moment
        leaves every completed block readable.

    Returns
    -------
    BatchResult
        One outcome per robot. Ctrl-C raises `fieldscout.errors.RunInterrupted` instead, within
        about a second, its ``result`` holding what was measured: running robots end with reason
        ``interrupted`` where they were, robots not started are ``not_run``.

    Raises
    ------
    fieldscout.errors.ConfigurationError
        A bad argument (``starts`` not of shape ``(N, 3)``, per-robot arrays of another length,
        a ``record`` that is not one of the modes...), named with what was wrong.
    fieldscout.errors.MissionError
        Mission text that does not parse or check (with its line and column).

    Examples
    --------
    Three robots follow the 0.5 isoline of a radial Gaussian, each with its own ``K1`` (a
    primitive given as the mission has the lets ``level``, ``K1`` and ``K2``):

    >>> import numpy as np
    >>> import fieldscout as fs
    >>> F = fs.fields.load("radial-gaussian")
    >>> starts = np.array([[1.2, 0.0, 1.5708], [0.0, 1.2, 3.1416], [-1.2, 0.0, -1.5708]])
    >>> res = fs.simulate_batch(F, fs.FollowIsoline(level=0.5, K1=4, K2=2), starts=starts, duration=20,
    ...                         params={"K1": np.array([2.0, 4.0, 8.0])}, threads=1)
    >>> res.counts()
    {'duration': 3}
    >>> np.hypot(res.final[:, 0], res.final[:, 1]).round(2)  # higher K1, closer to the isoline (r = 1.18)
    array([1.75, 1.49, 1.34])
    >>> [round(fs.theory.isoline_bias(F, 0.5, K1=k, K2=2, speed=1).r_star, 2) for k in (2, 4, 8)]  # Corollary 1
    [1.75, 1.49, 1.34]
    """
    box, robot = resolve_robot(field, domain, vehicle, sensor)
    vehicle, sensor = robot.vehicle, robot.sensor
    estimator = estimator if estimator is not None else BackwardDifference()
    _check_common(field, vehicle, sensor, estimator, on_exit, on_no_data)
    starts = check_starts(starts)
    n = len(starts)
    given_speeds = speeds is not None
    speeds = _as_array("speeds", vehicle.speed if speeds is None else speeds, n, positive=True)
    if given_speeds and "rate" in robot.chosen:  # one rate for all: enough readings for the fastest
        sensor = PointSensor(rate=default_rate(box, float(np.max(speeds))))
    n_steps = resolve_steps(duration, sensor.rate)
    every, keep_events = _record_every(record, n_steps)
    if not (isinstance(block_size, int | np.integer) and block_size > 0):
        raise ConfigurationError(f"block_size must be a positive integer, got {block_size!r}")
    threads = _threads(threads)
    ids = _robot_ids(ids, n)
    seqs = _seed_sequences(sensor, seeds, ids)
    seed_list = None if seeds is None else np.asarray(seeds)

    program = compile_plan(as_plan(mission))
    param_matrix = program.resolve_params(params, n)
    layout = st.Layout(program, estimator.window)
    out = check_out(out)  # a path; the folder itself is made ready by _batch_io.prepare_out
    job = _Job(
        field=field, program=program, layout=layout, params=param_matrix, starts=starts, speeds=speeds,
        seqs=seqs, sensor=sensor, dt=sensor.dt, n_steps=n_steps, every=every, keep_events=keep_events,
        box=np.array(box.as_tuple()), stop_rules=np.array([on_exit == "stop", on_no_data == "stop", bk.S_DURATION]),
        wmax=vehicle.turn_limit, block_size=int(block_size), out=Path(out) if out is not None else None,
        seed_list=seed_list, ids=ids, defaults=robot.meta(), vehicle=vehicle,
    )  # fmt: skip
    return job.run(threads, progress)








class _Job:
    def __init__(self, **kw):
        self.__dict__.update(kw)
        kernel = self.field.block_kernel()
        self.kernel = kernel if kernel is not None else numpy_kernel(self.field)
        p = self.program
        self.P = (p.nodes, p.code, p.exprs, p.consts, p.preds)
        self.sensor_p = np.array([self.sensor.bias, self.sensor.noise_std, self.sensor.quantum, self.sensor.dropout])
        self.stop = threading.Event()  # set on Ctrl-C (or a failed block): blocks halt between kernel calls
        self.memory = MemoryBudget()

    def blocks(self):
        n = len(self.starts)
        return [(a, min(a + self.block_size, n)) for a in range(0, n, self.block_size)]

    def run(self, threads: int, progress: bool) -> BatchResult:
        blocks = self.blocks()
        res = self._empty_result()
        if self.out is not None:
            prepare_out(self.out)
            self._write_info(complete=False)
        t0 = time.perf_counter()
        events = []
        bar = Progress(len(self.starts), progress)
        interrupted = False
        try:
            with bar, ThreadPoolExecutor(max_workers=threads) as pool:
                futures = [pool.submit(self._run_block, a, b, bar) for a, b in blocks]
                stored = 0
                try:
                    for f in futures:
                        self._store(res, f.result(), events)
                        stored += 1
                except BaseException as exc:
                    # halt the running blocks at their next kernel call; keep what they measured
                    self.stop.set()
                    for f in futures[stored:]:
                        f.cancel()
                    if not isinstance(exc, KeyboardInterrupt):
                        raise
                    interrupted = True
                    for f in futures[stored:]:
                        if not f.cancelled():
                            self._store(res, f.result(), events)
        finally:
            if self.out is not None:
                self._write_info(complete=bool((res.reason_code != NOT_RUN).all()), interrupted=interrupted)
        seconds = time.perf_counter() - t0
        if self.keep_events and self.out is None:
            res.events = events_frame(np.concatenate(events) if events else np.zeros((0, st.EV_COLS)), self.program)
        elif self.out is not None and self.keep_events:
            res.events = read_events(self.out)
        steps = int(np.sum(np.maximum(res.stop_sample, 0)))
        res.meta["timing"] = {
            "seconds": seconds, "agent_steps": steps, "agent_steps_per_s": steps / seconds if seconds else math.nan,
            "threads": threads, "block_size": self.block_size, "kernel": type(self.kernel).__name__,
            "compiled_field": bool(self.kernel.compiled),
        }  # fmt: skip
        if interrupted:
            res.meta["interrupted"] = True
            raise RunInterrupted(res, interrupted_message(res))
        return res

    # --- one block ------------------------------------------------------------------------
    def _run_block(self, a: int, b: int, bar):
        if self.stop.is_set():  # stopped before this block began: its robots are not run
            return None
        m = b - a
        x, y, th = (np.ascontiguousarray(self.starts[a:b, c]) for c in range(3))
        sin_th, cos_th = sin_cos(th)
        F, I = self.layout.new_state(m)
        params = np.ascontiguousarray(self.params[a:b])
        speed = np.ascontiguousarray(self.speeds[a:b])
        last_f = np.full((m, bk.LS_COLS), np.nan)
        last_i = np.zeros((m, bk.LI_COLS), dtype=np.int64)
        last_i[:, bk.LI_STOP] = bk.S_RUNNING
        if self.every:
            buf = SampleBuffer(m=m, n_rec=self.n_steps // self.every + 1, every=self.every, first=a, dt=self.dt,
                               memory=self.memory if self.out is None else None,
                               stream=self.out / f"samples-{self._tag(a)}.parquet" if self.out is not None else None)
        else:
            buf = None
            rec_f, rec_i = np.zeros((7, 1, 1)), np.zeros((2, 1, 1), dtype=np.int64)
        rules, end = self.stop_rules, self.n_steps
        per_step = m * (4 * len(self.program.nodes) + 8)
        ev = np.zeros((per_step * 4 if self.keep_events else 0, st.EV_COLS))
        ev_n = np.zeros(1, dtype=np.int64)
        chunks = []
        stack = np.zeros(self.program.max_stack)
        fvals = np.empty(m)
        wv = np.full(m, np.nan)
        stage = None if self.kernel.timed else self.kernel.exp_stage()
        if stage is not None:  # the field is evaluated inside the kernel, many periods per call
            G = stage
        else:
            evaluate = self.kernel.bind(m)
            empty = np.zeros(0)
            G = (0, empty, empty, empty, empty, empty, empty)
        R = (F, I, params, self.layout.vector, stack, ev, ev_n)
        streams = [self.sensor.stream(s) for s in self.seqs[a:b]] if self.seqs is not None else None
        noise = np.zeros((m, 1))
        drop = np.zeros((m, 1))
        chunk = NOISE_CHUNK if streams is not None else 1
        drawn = -1
        done_steps = 0
        k = 0
        last = self.n_steps + 1
        while k < last:
            if self.stop.is_set() and end == self.n_steps:  # one last period: every robot stops there
                rules, end, last = np.array([*self.stop_rules[:2], bk.S_INTERRUPTED]), k, k + 1
            if buf is not None:
                buf.make_room(k, last_i)
                rec_f, rec_i = buf.rec_f, buf.rec_i
            if streams is not None and k // NOISE_CHUNK != drawn:
                drawn = k // NOISE_CHUNK
                noise, drop = draw_noise(streams, min(NOISE_CHUNK, last - k), m)
            if self.keep_events and len(ev) - ev_n[0] < per_step:  # flush before it could overflow
                chunks.append(ev[: ev_n[0]].copy())
                ev_n[0] = 0
            if stage is None:  # a moving field is read at the period's time, t = k dt
                evaluate(x, y, fvals, k * self.dt) if self.kernel.timed else evaluate(x, y, fvals)
                k1 = k + 1
            else:
                k1 = min(last, k + PERIODS_PER_CALL)
                if streams is not None:
                    k1 = min(k1, (drawn + 1) * NOISE_CHUNK)
            if buf is not None:
                k1 = buf.end(k1)
            k, running = bk.run_periods(
                k, k1, chunk, self.keep_events, per_step, m, end, self.dt, fvals, x, y, th, sin_th,
                cos_th, wv, noise, drop, self.sensor_p, self.P, R, speed, self.wmax, self.box, rules,
                self.every, buf.row0 if buf is not None else 0, rec_f, rec_i, last_f, last_i, a, G,
            )  # fmt: skip
            if k - done_steps >= 64 or running == 0:
                bar.advance(m * (k - done_steps) / last)
                done_steps = k
            if running == 0:
                break
        bar.advance(m * (self.n_steps + 1 - done_steps) / (self.n_steps + 1))
        if self.keep_events:
            chunks.append(ev[: ev_n[0]].copy())
        events = np.concatenate(chunks) if chunks else np.zeros((0, st.EV_COLS))
        rec = buf.finish(k, last_i) if buf is not None else None
        out = {"a": a, "b": b, "last_f": last_f, "last_i": last_i, "events": events, "rec": rec}
        if self.out is not None:
            self._write_block(out)
        return out

    # --- assembling ---------------------------------------------------------------------------
    def _outcome(self, out) -> dict[str, np.ndarray]:
        return block_outcome(out, self.starts, self.speeds)

    def _store(self, res: BatchResult, out, events: list):
        if out is None:
            return
        a, b = out["a"], out["b"]
        o = self._outcome(out)
        res.final[a:b] = np.column_stack([o["x"], o["y"], o["theta"]])
        res.reason_code[a:b] = o["reason_code"]
        res.stop_sample[a:b] = o["stop_sample"]
        res.last_reading[a:b] = o["last_reading"]
        res.last_f[a:b] = o["last_f"]
        res.last_atom[a:b] = o["last_atom"]
        res.error[a:b] = np.column_stack([o["err_code"], o["err_node"], o["err_value"]])
        if self.out is None:
            if out["rec"] is not None:
                res.samples.add(a, *out["rec"])
            if self.keep_events:
                events.append(out["events"])

    def _empty_result(self) -> BatchResult:
        n = len(self.starts)
        nan = lambda *s: np.full(s, np.nan)  # noqa: E731
        res = BatchResult(
            starts=self.starts.copy(), final=nan(n, 3), reason_code=np.full(n, NOT_RUN, dtype=np.int64),
            stop_sample=np.full(n, -1, dtype=np.int64), last_reading=nan(n), last_f=nan(n),
            last_atom=np.full(n, -1, dtype=np.int64), error=np.zeros((n, 3)), speeds=self.speeds.copy(), dt=self.dt,
            labels=list(self.program.labels), param_names=list(self.program.param_names), params=self.params,
            every=self.every, error_text=dict(ERROR_TEXT), meta=self._meta(), field_obj=self.field,
            seed_base=self.sensor.seed_sequence if self.sensor.is_random else None, seeds=self.seed_list,
            ids=self.ids.copy(),
        )  # fmt: skip
        if self.every:
            res.samples = _MemorySamples(self.every) if self.out is None else _ParquetSamples(self.out)
        return res

    def _meta(self) -> dict:
        # what `simulate` records of a run, so a reader of a batch (or its folder's run.json)
        # knows the vehicle and the sensor; per-robot speeds are in the final table
        s, v = self.sensor, self.vehicle
        return {"field": getattr(self.field, "name", type(self.field).__name__), "mission": self.program.plan.source,
                "n_steps": self.n_steps, "dt": self.dt, "record_every": self.every,
                "speed": v.speed, "max_turn_rate": v.max_turn_rate, "rate": s.rate, "noise_std": s.noise_std,
                "bias": s.bias, "quantum": s.quantum, "dropout": s.dropout, "domain": self.box.tolist(),
                **_frame_meta(self.field), "defaults": self.defaults}  # fmt: skip

    # --- streaming ------------------------------------------------------------------------------
    def _tag(self, a: int) -> str:
        return f"{a // self.block_size:05d}"

    def _write_info(self, complete: bool, interrupted: bool = False):
        info = {
            "n": len(self.starts), "dt": self.dt, "every": self.every, "labels": list(self.program.labels),
            "param_names": list(self.program.param_names), "error_text": {str(k): v for k, v in ERROR_TEXT.items()},
            "block_size": self.block_size, "complete": complete, "interrupted": interrupted, "meta": self._meta(),
        }  # fmt: skip
        write_json_atomic(info, self.out / "run.json")

    def _write_block(self, out):
        # each file under a temporary name, renamed when whole; the final table last: its
        # presence marks the block as complete (`load_batch` reads only complete blocks)
        tag = self._tag(out["a"])  # the samples file was written (and renamed) as the block ran
        if self.keep_events:
            table = events_frame(out["events"], self.program, arrow=True)
            write_table_atomic(table, self.out / f"events-{tag}.parquet")
        table = final_table(out["a"], self._outcome(out), self.params[out["a"] : out["b"]], self.program.param_names)
        write_table_atomic(table, self.out / f"final-{tag}.parquet")
