"""What the LLVM IR of a compiled numba kernel says: per function of ours, the calls left out of line,
array allocations, reference counting and sin/cos calls.

Examples
--------
>>> short_name("_ZN13beetleleg_gen9generated8two_link12_locate_freeB3v13")
'_locate_free'
>>> short_name("NRT_incref") is None
True
"""

from __future__ import annotations

import re

__all__ = ["short_name", "calls_per_function", "vector_code"]

#: our functions' mangled names start so (the generated modules live in beetleleg_gen.generated)
_OURS = "_ZN13beetleleg_gen"


def short_name(mangled: str) -> str | None:
    """A function of ours by its name from a mangled one (length-prefixed components
    ``beetleleg_gen.generated.<module>.<function>``), or None for anything else."""
    if not mangled.startswith(_OURS):
        return None
    i, parts = 3, []
    while i < len(mangled) and mangled[i].isdigit():
        j = i
        while mangled[j].isdigit():
            j += 1
        n = int(mangled[i:j])
        parts.append(mangled[j:j + n])
        i = j + n
    return parts[-1] if len(parts) >= 4 else None


def calls_per_function(dispatcher) -> dict:
    """For each function of ours in the LLVM IR of the dispatcher's first signature: NRT reference counts
    and allocations, our functions it calls (not inlined) and its sin/cos calls."""
    ir = dispatcher.inspect_llvm(dispatcher.signatures[0])
    llvm = {}
    for block in ir.split("\ndefine ")[1:]:
        fn = short_name(re.match(r'[^@]*@"?([^"(\s]+)', block).group(1))
        if fn is None:
            continue
        calls = re.findall(r"call [^@]*@\"?([A-Za-z_][A-Za-z0-9_.]*)", block)
        llvm[fn] = {"NRT_incref": sum(c == "NRT_incref" for c in calls),
                    "NRT_decref": sum(c == "NRT_decref" for c in calls),
                    "NRT_alloc": sum(c.startswith("NRT_MemInfo_alloc") for c in calls),
                    "calls_not_inlined": sorted({short_name(c) for c in calls if short_name(c)}),
                    "sin_cos_calls": sum(c in ("llvm.sin.f64", "llvm.cos.f64") for c in calls)}
    return llvm


def vector_code(dispatcher) -> dict:
    """How a compiled loop came out: the vector widths of doubles in its LLVM IR, its packed double
    instructions on zmm / ymm / xmm registers and its scalar double instructions (``inspect_asm``), and
    whether it is vectorised (a vector of at least 4 doubles)."""
    sig = dispatcher.signatures[0]
    ir, asm = dispatcher.inspect_llvm(sig), dispatcher.inspect_asm(sig)
    widths = sorted({int(w) for w in re.findall(r"<(\d+) x double>", ir)})
    packed = {reg: len(re.findall(rf"\bv\w+pd\s[^\n]*%{reg}", asm)) for reg in ("zmm", "ymm", "xmm")}
    return {"ir_vector_widths": widths, **{f"packed_pd_{k}": v for k, v in packed.items()},
            "scalar_sd": len(re.findall(r"\bv\w+sd\s", asm)), "vectorised": bool(widths) and max(widths) >= 4}
