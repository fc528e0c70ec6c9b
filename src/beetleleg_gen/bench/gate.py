"""The accuracy gate: a contender counts only where it reproduces the converged reference -- every case's
xtravel within ``ACCURACY_MM`` (1e-5 mm) and the same stop reason -- and each fixed-step contender runs at
the largest step of ``H_LIST_MS`` that passes.

Examples
--------
>>> accuracy_gate(np.array([1.0, 2.0]), np.array([1.0, 2.000004]), [1, 2], [1, 2])["accurate"]
True
>>> accuracy_gate(np.array([1.0, 2.0]), np.array([1.0, 2.00002]), [1, 2], [1, 2])["accurate"]
False
>>> ref = {"runs": Results(np.array([1.0]), np.array([3]), np.array([10]))}
>>> at = lambda h_s, _set: Results(np.array([1.0 + h_s ** 4 * 1e6]), np.array([3]), np.array([int(1e-3 / h_s)]))
>>> ch = choose_h("toy", at, ref, (10.0, 5.0, 2.0, 1.0))
>>> ch["h_ms"], [t["accurate"] for t in ch["tries"]]
(1.0, [False, False, False, True])
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from beetleleg_gen.bench import kernel_calls as kc
from beetleleg_gen.bench.config import ACCURACY_MM
from beetleleg_gen.bench.timing import log

__all__ = ["Results", "accuracy_gate", "choose_h", "entry"]


@dataclass
class Results:
    """What the gate compares: xtravel (mm), stop reason index and RK4 steps of each case."""

    xtravel_mm: np.ndarray
    reasons: np.ndarray
    steps: np.ndarray

    @classmethod
    def from_outs(cls, outs: np.ndarray, layout: dict) -> "Results":
        """From out rows laid out as ``layout`` (the kernels' :func:`~beetleleg_gen.bench.kernel_calls.out_layout`,
        or the C's)."""
        return cls(*kc.decode_outs(outs, layout))


def accuracy_gate(ref_xtravel_mm, xtravel_mm, ref_reasons, reasons, tol_mm: float = ACCURACY_MM) -> dict:
    """Does a contender reproduce the reference? Every case's xtravel within ``tol_mm`` and the same
    stop reason.

    Returns
    -------
    dict
        ``accurate`` (bool), ``max_xtravel_error_mm``, ``worst_case`` (index), ``reason_mismatches``.
    """
    ref = np.asarray(ref_xtravel_mm, dtype=float)
    x = np.asarray(xtravel_mm, dtype=float)
    err = np.abs(x - ref)
    err = np.where(np.isfinite(err), err, np.inf)
    mism = int(np.sum(np.asarray(ref_reasons) != np.asarray(reasons)))
    worst = int(np.argmax(err)) if len(err) else -1
    emax = float(err.max()) if len(err) else 0.0
    return {"accurate": bool(emax <= tol_mm and mism == 0), "max_xtravel_error_mm": emax,
            "worst_case": worst, "reason_mismatches": mism}


def choose_h(name: str, results_at, ref: dict, h_list_ms) -> dict:
    """The largest h (ms) of ``h_list_ms`` whose results pass the gate on every set of ``ref``.

    ``results_at(h_s, set_name)`` -> Results. Returns the choice (``h_ms``, None when no step passes), its
    gate per set, every try and the results at the chosen h."""
    tries, gates, keep = [], {}, {}
    for h_ms in h_list_ms:
        ok, gates, keep = True, {}, {}
        for set_name, r in ref.items():
            res = results_at(h_ms / 1000.0, set_name)
            gate = accuracy_gate(r.xtravel_mm, res.xtravel_mm, r.reasons, res.reasons)
            gates[set_name], keep[set_name] = gate, res
            ok &= gate["accurate"]
        tries.append({"h_ms": h_ms, "accurate": ok,
                      "max_xtravel_error_mm": {k: v["max_xtravel_error_mm"] for k, v in gates.items()}})
        if ok:
            return {"h_ms": h_ms, "gate": gates, "tries": tries, "results": keep}
    log(f"bench: {name}: no step of {list(h_list_ms)} ms meets {ACCURACY_MM} mm")
    return {"h_ms": None, "gate": gates, "tries": tries, "results": keep}


def entry(ch: dict, set_name: str, **extra) -> dict:
    """A fixed-step contender's part of bench.json before timing, from its :func:`choose_h` choice."""
    return {"set": set_name, "h_ms": ch["h_ms"], "accurate": ch["h_ms"] is not None, "gate": ch["gate"],
            "h_tries": ch["tries"], **extra}
