"""The bench of one model, step by step: cases, reference, gates, timings of the compiled contenders
(interleaved repeat by repeat), the batch kernel's bit-identity across thread counts, then what a user
would write (lambdify + solve_ivp, a numpy RK4 loop), then the summary.

Each contender uses its cheapest accurate setting (:mod:`~beetleleg_gen.bench.gate`); rows at h = 0.1 ms
(simulate's default) show the cost per step where the steps, not the event location, dominate a run.
"""

from __future__ import annotations

import numpy as np

from beetleleg_gen.bench import kernel_calls as kc
from beetleleg_gen.bench.cases import bench_cases, permuted
from beetleleg_gen.bench.config import DOPRI5_RTOL_LIST, H_DEFAULT_MS, H_REF_CHECK_MS, H_REF_MS, PRANGE_CHUNK
from beetleleg_gen.bench.contenders.dopri5 import Dopri5Runs, choose_rtol
from beetleleg_gen.bench.contenders.c_harness import C_FROZEN_SPEC_SHA256, CRuns, check_c_rhs, lane_utilisation
from beetleleg_gen.bench.contenders.numba_kernels import (NumbaRuns, chunked, chunksize_context, numba_results,
                                                          numba_threads, on_threads, set_numba_threads)
from beetleleg_gen.bench.gate import accuracy_gate, choose_h, entry
from beetleleg_gen.bench.reference import reference
from beetleleg_gen.bench.summary import summarise
from beetleleg_gen.bench.timing import CpuMeter, log, paired, rate, time_interleaved
from beetleleg_gen.kernels import get_model

__all__ = ["ModelBench", "bench_model"]

#: the seed of the shuffled order of the sweep's cases
_SHUFFLE_SEED = 1992


def bench_model(bm, s, cbuild) -> dict:
    """Every contender on one model: gate, then time. Returns the model's part of bench.json.

    ``bm`` is a :class:`~beetleleg_gen.bench.config.BenchModel`, ``s`` the
    :class:`~beetleleg_gen.bench.config.Settings`, ``cbuild`` the C build (None: the C is not wanted).
    """
    return ModelBench(bm, s, cbuild).run()


class ModelBench:
    """The state of one model's bench while its steps run; :meth:`run` runs them in order."""

    def __init__(self, bm, s, cbuild):
        self.bm, self.s, self.cbuild = bm, s, cbuild
        self.model = get_model(bm.name)
        self.runs_c, self.sweep_c = bench_cases(self.model, bm, s.quick)
        self.cases = {"runs": self.runs_c, "sweep": self.sweep_c}
        self.nb = NumbaRuns(self.model, bm.mode)
        self.run_name, self.batch_name = kc.run_name(bm.mode), kc.batch_name(bm.mode)
        self.th = s.threads or numba_threads()
        self.notes: list[str] = []
        self.con: dict = {}
        self.res: dict = {}
        self.lam = self.crun = self.ref = None
        self.chn = self.chc = self.chs = self.chd = None
        self.dp = Dopri5Runs(self.model, bm.mode)
        self.fns: dict = {"runs": {}, "sweep": {}}
        self.work: dict = {}
        self.timings: dict = {}
        self.rhs_n, self.rhs_name = 0, None

    def run(self) -> dict:
        """Every step; returns the model's part of bench.json."""
        self._describe()
        self._load_lambdified()
        log(f"bench: {self.bm.name}: reference (RK4 h = {H_REF_MS} ms, checked at {H_REF_CHECK_MS} ms and with "
            f"DOP853)")
        set_numba_threads(self.th)
        self.ref, self.res["reference"] = reference(self.model, self.nb, self.lam, self.cases, self.notes)
        log(f"bench: {self.bm.name}: gates")
        self._gate_numba()
        self._gate_dopri5()
        self._gate_c()
        log(f"bench: {self.bm.name}: timing the compiled contenders")
        self._plan_single_rows()
        self._plan_default_step_rows()
        self._plan_batch_rows()
        self._plan_lanes_rows()
        self._plan_simd_rows()
        self._plan_default_step_sweep_rows()
        self._plan_rhs_rows()
        self._plan_dopri5_rows()
        self._time_compiled()
        self._check_batch_bit_identical()
        self._check_lanes()
        self._tuning()
        self._user_contenders()
        summarise(self.res, self.timings, self.work)
        return self.res

    # -- the steps --------------------------------------------------------------------------------------
    @property
    def hn(self):
        """The numba kernels' chosen step (ms), None when none is accurate."""
        return self.chn["h_ms"]

    def _add(self, set_name: str, key: str, go, runs: int, steps: int, e: dict | None = None) -> None:
        """A timed row: its entry (when given), its function and its work (runs, RK4 steps)."""
        if e is not None:
            self.con[key] = e
        self.fns[set_name][key] = go
        self.work[key] = (runs, steps)

    def _describe(self) -> None:
        runs_c, sweep_c = self.runs_c, self.sweep_c
        self.res.update({"mode": self.bm.mode, "run_kernel": self.run_name, "batch_kernel": self.batch_name,
                         "cases": {k: len(v) for k, v in self.cases.items()},
                         "runs_cases": [runs_c.label(i) for i in range(len(runs_c))],
                         "sweep_grid": {k: sorted(set(getattr(sweep_c, k).tolist())) for k in ("x_mm", "y_mm", "T2")},
                         "parallel_threads": self.th, "contenders": self.con, "notes": self.notes})
        if self.nb.batch is None:
            self.notes.append(f"{self.batch_name} is not in generated/{kc.module_file(self.model)} yet: "
                              "the batch rows (numba batch, parallel speed-up) are skipped")

    def _load_lambdified(self) -> None:
        from beetleleg_gen.bench.contenders.lambdified import Lambdified

        try:
            self.lam = Lambdified(self.model, self.bm.mode)
        except ImportError as exc:
            self.notes.append(f"sympy, scipy or derive/ not importable ({exc}): the lambdify rows are skipped")

    def _gate_numba(self) -> None:
        nb, cases = self.nb, self.cases
        self.chn = choose_h("numba", lambda h, k: numba_results(nb, cases[k], h, one_at_a_time=k == "runs"),
                            self.ref, self.s.h_list_ms)
        self.con["numba"] = entry(self.chn, "runs", how=f"{self.run_name} called once per case from Python")

    def _gate_dopri5(self) -> None:
        """The adaptive kernels' loosest accurate rtol (both sets)."""
        dp = self.dp
        if dp.run is None or dp.batch is None:
            self.notes.append(f"run_dopri5 / run_batch_dopri5 are not in generated/{kc.module_file(self.model)}: "
                              "the dopri5 rows are skipped")
            return
        log(f"bench: {self.bm.name}: dopri5 gate")
        ch = self.chd = choose_rtol(dp, self.cases, self.ref, DOPRI5_RTOL_LIST)
        self.con["dopri5"] = {"set": "runs", "rtol": ch["rtol"], "atol": ch["atol"], "accurate": ch["rtol"] is not None,
                              "gate": ch["gate"], "rtol_tries": ch["tries"],
                              "steps_note": "accepted adaptive steps (7 stages, FSAL: 6 right-hand sides each), "
                                            "not comparable with RK4 steps",
                              "how": "run_dopri5 called once per case from Python"}

    def _plan_dopri5_rows(self) -> None:
        """run_dopri5 one call per case (runs set) and run_batch_dopri5 on one thread and on all (sweep set),
        timed interleaved with the RK4 rows at their cheapest accurate step."""
        ch, dp = self.chd, self.dp
        if ch is None or ch["rtol"] is None:
            return
        rtol, runs_c, sweep_c = ch["rtol"], self.runs_c, self.sweep_c
        self._add("runs", "dopri5", dp.single(runs_c, rtol)[0], len(runs_c), int(ch["results"]["runs"].steps.sum()))
        steps = int(ch["results"]["sweep"].steps.sum())
        for t_ in sorted({1, self.th}):
            self._add("sweep", f"dopri5_batch_{t_}thread", on_threads(t_, dp.batched(sweep_c, rtol)[0]),
                      len(sweep_c), steps,
                      {**{k: v for k, v in self.con["dopri5"].items() if k != "how"}, "set": "sweep", "threads": t_,
                       "how": f"run_batch_dopri5, prange over cases, {t_} thread(s)"})

    def _gate_c(self) -> None:
        cbuild, model, bm, notes, cases = self.cbuild, self.model, self.bm, self.notes, self.cases
        if cbuild is None:
            return
        if cbuild.lib is None:
            notes.append(f"C rows skipped: {cbuild.reason}")
            return
        crun = self.crun = CRuns(cbuild, bm, kc.stop_limits(model, self.nb.stops))
        check = self.res["c_rhs_check"] = check_c_rhs(crun, model, bm)
        if kc.spec_sha256(model) != C_FROZEN_SPEC_SHA256[bm.name]:
            notes.append(f"the spec of {bm.name} changed since the C was transcribed (SPEC_SHA256 differs); the C "
                         f"right-hand side agrees to {check['max_rel_diff']:.1e} (relative)")
        if not check["agrees"]:
            notes.append("the frozen C right-hand side no longer agrees with the generated kernel: "
                         "re-transcribe bench/*_rhs.h (the C rows are still gated on xtravel)")

        def c_results(h, k, lockstep=False):
            go, _, outs = crun.lockstep(cases[k], h, 1) if lockstep else crun.scalar(cases[k], h)
            go()
            return crun.decode(outs)
        self.chc = choose_h("c", c_results, self.ref, self.s.h_list_ms)
        self.con["c"] = entry(self.chc, "runs", how="bench/leg_rk4.c run loop, all cases in one call")
        self.con["c_sweep"] = entry(self.chc, "sweep", how="the same, on the sweep set")
        self.chs = choose_h("c_simd", lambda h, k: c_results(h, k, lockstep=True), {"sweep": self.ref["sweep"]},
                            self.s.h_list_ms)

    def _plan_single_rows(self) -> None:
        """numba one call per case and its batch kernel on one thread (runs set); the scalar C (both sets)."""
        runs_c, sweep_c, nb, chn, chc = self.runs_c, self.sweep_c, self.nb, self.chn, self.chc
        if self.hn is not None:
            h = self.hn / 1000.0
            work = (len(runs_c), int(chn["results"]["runs"].steps.sum()))
            self._add("runs", "numba", nb.single(runs_c, h)[0], *work)
            if nb.batch is not None:
                self._add("runs", "numba_batch_1thread_runs", on_threads(1, nb.batched(runs_c, h)[0]), *work,
                          entry(chn, "runs", threads=1, how=f"{self.batch_name}, all cases in one call, 1 thread"))
        if chc is not None and chc["h_ms"] is not None:
            hc = chc["h_ms"] / 1000.0
            self._add("runs", "c", self.crun.scalar(runs_c, hc)[0], len(runs_c),
                      int(chc["results"]["runs"].steps.sum()))
            self._add("sweep", "c_sweep", self.crun.scalar(sweep_c, hc)[0], len(sweep_c),
                      int(chc["results"]["sweep"].steps.sum()))

    def _plan_default_step_rows(self) -> None:
        """numba and C at simulate's default step, where the steps dominate a run's cost (accurate: finer
        than the chosen h)."""
        h_def = H_DEFAULT_MS
        if self.hn is None or not self.hn > h_def or self.crun is None:
            return
        out_n = self.nb.single(self.runs_c, h_def / 1000.0)
        out_n[0]()
        out_c = self.crun.scalar(self.runs_c, h_def / 1000.0)
        out_c[0]()
        ref = self.ref["runs"]
        for key, (go, _, outs), decode, how in (
                ("numba_h0.1", out_n, self.nb.decode, f"{self.run_name} at h = 0.1 ms (simulate's default)"),
                ("c_h0.1", out_c, self.crun.decode, "C at h = 0.1 ms")):
            r = decode(outs)
            g = accuracy_gate(ref.xtravel_mm, r.xtravel_mm, ref.reasons, r.reasons)
            self._add("runs", key, go, len(self.runs_c), int(r.steps.sum()),
                      {"set": "runs", "base": "c_h0.1", "h_ms": h_def, "accurate": g["accurate"],
                       "gate": {"runs": g}, "how": how})

    def _plan_batch_rows(self) -> None:
        """The batch kernel on one thread and on all (sweep set)."""
        if self.nb.batch is None or self.hn is None:
            return
        h = self.hn / 1000.0
        steps = int(self.chn["results"]["sweep"].steps.sum())
        for t_ in sorted({1, self.th}):
            self._add("sweep", f"numba_batch_{t_}thread", on_threads(t_, self.nb.batched(self.sweep_c, h)[0]),
                      len(self.sweep_c), steps,
                      entry(self.chn, "sweep", threads=t_, how=f"{self.batch_name}, prange over cases, {t_} thread(s)"))
        if self.th > 1:
            self._plan_balanced_batch_rows(h, steps)

    def _plan_lanes_rows(self) -> None:
        """The lock-step lane kernel (the checked-in one, or with ``--lanes W`` one of W lanes) on one thread
        and on all (sweep set), one block of lanes per thread."""
        nb = self.nb
        if nb.lanes is None or self.hn is None:
            return
        h = self.hn / 1000.0
        st = self.chn["results"]["sweep"].steps
        for t_ in sorted({1, self.th}):
            go, _, _, vsteps = nb.laned(self.sweep_c, h, t_)
            go()
            self._add("sweep", f"numba_lanes_{t_}thread", on_threads(t_, go), len(self.sweep_c), int(st.sum()),
                      entry(self.chn, "sweep", threads=t_, lanes=nb.lane_width, blocks=t_,
                            lane_utilisation=float(st.sum() / (nb.lane_width * vsteps.sum())),
                            how=f"run_batch_lanes[{self.bm.mode}]: {nb.lane_width} cases per block in lock-step "
                                f"(SIMD), lanes refilled from the cases not yet taken as runs stop, {t_} block(s) on {t_} thread(s)"))

    def _plan_default_step_sweep_rows(self) -> None:
        """With a lane kernel: the sweep set at h = 0.1 ms, where the steps (vectorised) rather than the
        located stops (scalar, in the lane kernel and in the C lock-step alike) dominate a run -- scalar C,
        run_batch and the lane kernel on 1 thread, and the C lock-step on 1 thread."""
        nb, h_def = self.nb, H_DEFAULT_MS
        if nb.lanes is None or self.crun is None or self.hn is None or not self.hn > h_def:
            return
        h, ref, sweep_c = h_def / 1000.0, self.ref["sweep"], self.sweep_c
        rows = [("c_sweep_h0.1", self.crun.scalar(sweep_c, h), self.crun.decode, "C scalar at h = 0.1 ms")]
        rows.append(("numba_batch_1thread_h0.1", nb.batched(sweep_c, h), nb.decode, "run_batch at h = 0.1 ms"))
        go, y, o, _ = nb.laned(sweep_c, h, 2)
        rows.append(("numba_lanes_1thread_h0.1", (go, y, o), nb.decode, "run_batch_lanes at h = 0.1 ms"))
        if self.chs is not None and self.chs["h_ms"] is not None:
            rows.append(("c_simd_1thread_h0.1", self.crun.lockstep(sweep_c, h, 1), self.crun.decode,
                         "C lock-step at h = 0.1 ms"))
        for key, (go, _, outs), decode, how in rows:
            go = on_threads(1, go)
            go()
            r = decode(outs)
            g = accuracy_gate(ref.xtravel_mm, r.xtravel_mm, ref.reasons, r.reasons)
            self._add("sweep", key, go, len(sweep_c), int(r.steps.sum()),
                      {"set": "sweep", "base": "c_sweep_h0.1", "h_ms": h_def, "accurate": g["accurate"],
                       "gate": {"sweep": g}, "threads": 1, "how": how + ", 1 thread"})

    def _tuning(self) -> None:
        """The torque tuner, one position after another (tune) and in lanes (tune_lanes), on the sweep set's
        positions at the chosen step (:mod:`~beetleleg_gen.bench.tuning`)."""
        from beetleleg_gen.bench.tuning import tuning_bench

        if self.hn is None or not self.model.driven:
            return
        log(f"bench: {self.bm.name}: the tuner, scalar and in lanes")
        r = tuning_bench(self.model, self.bm.mode, self.sweep_c, self.hn, self.th, self.s.repeats, self.s.min_time)
        if r:
            self.res["tuning"] = r

    def _check_lanes(self) -> None:
        """The lane kernel bit for bit equal to one call per case (on 1 and all threads, on shuffled cases),
        and how its stage loop compiled."""
        from beetleleg_gen.bench.llvm_ir import vector_code

        nb, sweep_c, th = self.nb, self.sweep_c, self.th
        if nb.lanes is None or self.hn is None:
            return
        h = self.hn / 1000.0
        go, y1, o1 = nb.single(sweep_c, h)
        go()
        same = []
        perm = np.random.default_rng(_SHUFFLE_SEED).permutation(len(sweep_c))
        for t_, order in ((1, None), (th, None), (th, perm)):
            c = sweep_c if order is None else permuted(sweep_c, order)
            set_numba_threads(t_)
            go, y, o, _ = nb.laned(c, h, 2 * t_ + 1)
            go()
            if order is not None:
                inv = np.argsort(order)
                y, o = y[inv], o[inv]
            same.append(np.array_equal(o, o1, equal_nan=True) and np.array_equal(y, y1, equal_nan=True))
        set_numba_threads(th)
        self.res["lanes_bit_identical"] = bool(all(same))
        self.res["lanes_bit_identical_compares"] = (
            f"run_batch_lanes[{self.bm.mode}] on 1 and {th} thread(s) (and on the shuffled cases), "
            f"{nb.lane_width} lanes, against {self.run_name} once per case, all {len(sweep_c)} sweep cases")
        fresh = kc.lane_step_compiled(self.model, self.bm.mode)
        if fresh is not None:
            self.res["lanes_stage_code"] = vector_code(fresh)

    def _plan_balanced_batch_rows(self, h: float, steps: int) -> None:
        """numba splits a prange into one contiguous chunk per thread: the speed-up that split allows, from
        the runs' step counts, and the batch with the cases shuffled (a balanced split) and with small chunks
        handed out dynamically."""
        th, sweep_c, res = self.th, self.sweep_c, self.res
        st = self.chn["results"]["sweep"].steps
        res["static_split_speedup_bound"] = float(st.sum() / max(c.sum() for c in np.array_split(st, th)))
        perm = np.random.default_rng(_SHUFFLE_SEED).permutation(len(sweep_c))
        res["shuffled_split_speedup_bound"] = float(st[perm].sum() / max(c.sum() for c in
                                                                         np.array_split(st[perm], th)))
        self._add("sweep", f"numba_batch_{th}thread_shuffled",
                  on_threads(th, self.nb.batched(permuted(sweep_c, perm), h)[0]), len(sweep_c), steps,
                  entry(self.chn, "sweep", threads=th,
                        how=f"{self.batch_name}, {th} threads, the sweep's cases in a shuffled order"))
        if chunksize_context(1) is not None:
            self._add("sweep", f"numba_batch_{th}thread_chunk{PRANGE_CHUNK}",
                      on_threads(th, chunked(self.nb.batched(sweep_c, h)[0])), len(sweep_c), steps,
                      entry(self.chn, "sweep", threads=th, chunksize=PRANGE_CHUNK,
                            how=f"{self.batch_name}, {th} threads, numba.parallel_chunksize({PRANGE_CHUNK})"))

    def _plan_simd_rows(self) -> None:
        """The C lock-step SIMD groups on one thread and (with OpenMP) on two (sweep set)."""
        chs, cbuild, sweep_c = self.chs, self.cbuild, self.sweep_c
        if chs is None:
            return
        if chs["h_ms"] is None:
            self.con["c_simd_1thread"] = entry(chs, "sweep", threads=1)
            return
        h = chs["h_ms"] / 1000.0
        st = chs["results"]["sweep"].steps
        ref = self.ref["sweep"]
        for t_ in sorted({1, 2 if cbuild.openmp else 1}):
            go, _, outs = self.crun.lockstep(sweep_c, h, t_)
            go()
            r = self.crun.decode(outs)
            self._add("sweep", f"c_simd_{t_}thread", go, len(sweep_c), int(st.sum()),
                      entry(chs, "sweep", threads=t_, lanes=cbuild.lanes,
                            lane_utilisation=lane_utilisation(st, cbuild.lanes, self.crun.vector_steps),
                            gate_at_this_thread_count=accuracy_gate(ref.xtravel_mm, r.xtravel_mm, ref.reasons,
                                                                    r.reasons),
                            how=f"bench/leg_rk4.c: {cbuild.lanes} runs per thread in lock-step (SIMD, libmvec sin/cos), "
                                f"each lane refilled with the next case as its run stops, {t_} thread(s)"))

    def _plan_rhs_rows(self) -> None:
        """One right-hand side alone, in a compiled loop (each evaluation feeds the next, as RK4's stages do)."""
        if self.crun is None:
            return
        crun = self.crun
        y0, p0, tau0 = self.runs_c.y0s[0], self.runs_c.ps[0], self.runs_c.taus[0]
        loop, self.rhs_name = self.nb.rhs_loop()
        loop(10, y0, p0, tau0)
        rhs_n = self.rhs_n = 20000 if self.s.quick else 100000
        self.fns["runs"]["rhs_numba"] = lambda: loop(rhs_n, y0, p0, tau0)
        self.fns["runs"]["rhs_c"] = lambda: crun.rhs_loop(rhs_n, y0, p0, tau0)

    def _time_compiled(self) -> None:
        """Time every planned row, the rows of a set interleaved repeat by repeat; then rates per row."""
        timings, res = self.timings, self.res
        res["other_processes_cores_busy"] = {}
        for set_name, fns in self.fns.items():
            if fns:
                meter = CpuMeter()
                timings.update(time_interleaved(fns, self.s.repeats, self.s.min_time))
                res["other_processes_cores_busy"][set_name] = meter.other_cores()
        set_numba_threads(self.th)
        rhs_t = {k: timings.pop(k) for k in ("rhs_numba", "rhs_c") if k in timings}
        if rhs_t:
            n, name = self.rhs_n, self.rhs_name
            res["rhs_eval_ns"] = {"numba": 1e9 * rhs_t["rhs_numba"].median / n,
                                  "c": 1e9 * rhs_t["rhs_c"].median / n,
                                  "numba_over_c": 1.0 / paired(rhs_t["rhs_numba"], rhs_t["rhs_c"])["median"],
                                  "evaluations_per_call": n,
                                  "numba_function": name,
                                  "how": f"{name} in an njit loop and the C right-hand side in a C loop, "
                                         f"each evaluation's result feeding the next state"}
        for key, t in timings.items():
            self.con[key].update(rate(t, *self.work[key]))

    def _check_batch_bit_identical(self) -> None:
        """Bit-identical batch results whatever the thread count (and chunking, and order), and equal to one
        call per case."""
        nb, sweep_c, th = self.nb, self.sweep_c, self.th
        if nb.batch is None or self.hn is None:
            return
        h = self.hn / 1000.0
        got = []
        for t_ in sorted({1, th}):
            set_numba_threads(t_)
            go, y_ends, outs = nb.batched(sweep_c, h)
            go()
            got.append((y_ends, outs))
            if t_ > 1 and chunksize_context(1) is not None:
                go, y_ends, outs = nb.batched(sweep_c, h)
                chunked(go)()
                got.append((y_ends, outs))
            if t_ > 1:
                perm = np.random.default_rng(_SHUFFLE_SEED).permutation(len(sweep_c))
                go, y_ends, outs = nb.batched(permuted(sweep_c, perm), h)
                go()
                inv = np.argsort(perm)
                got.append((y_ends[inv], outs[inv]))
        set_numba_threads(th)
        go, y1, o1 = nb.single(sweep_c, h)
        go()
        self.res["batch_bit_identical"] = bool(all(np.array_equal(o, o1, equal_nan=True) and
                                                   np.array_equal(y, y1, equal_nan=True) for y, o in got))
        self.res["batch_bit_identical_compares"] = (
            f"{self.batch_name} on {sorted({1, th})} thread(s) (and with parallel_chunksize({PRANGE_CHUNK}), and "
            f"on the shuffled cases) against {self.run_name} once per case, all {len(sweep_c)} sweep cases")

    def _user_contenders(self) -> None:
        """What a user would write: lambdify + solve_ivp (each method), and a numpy RK4 loop."""
        from beetleleg_gen.bench.contenders.numpy_rk4 import bench_numpy_rk4
        from beetleleg_gen.bench.contenders.solve_ivp import bench_solve_ivp

        if self.lam is None:
            return
        con, name = self.con, self.bm.name
        log(f"bench: {name}: lambdify + solve_ivp")
        best = None
        for method in self.s.solve_ivp_methods:
            key = f"solve_ivp_{method}"
            con[key] = bench_solve_ivp(self.lam, method, self.runs_c, self.ref["runs"], self.s)
            if con[key]["accurate"] and (best is None or con[key]["runs_per_s"] > con[best]["runs_per_s"]):
                best = key
        self.res["solve_ivp_best"] = best
        log(f"bench: {name}: numpy RK4 loop")
        con["numpy_rk4"] = bench_numpy_rk4(self.lam, self.runs_c, self.ref["runs"], self.s, self.hn)
