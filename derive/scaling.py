"""How the checked derivation scales with the number of links: ``python -m beetleleg_gen.derive.scaling``.

For each ``n`` it builds an ``n``-link chain (:func:`chain_spec`: a leg whose
second joint is driven, every link carrying a mass at its middle and the last
the body at its end) and times :func:`beetleleg_gen.derive.pipeline.derive_checked`'s
stages: ``derive`` (chain and equations), ``check`` (exact cross-check with
sympy.physics.mechanics and the mass-matrix check), ``render`` (code generation)
and ``energy`` (the energy run of the rendered module). A benchmark to read, not
a timed test: the seconds depend on the machine and its load.

Examples
--------
>>> spec = chain_spec(4)
>>> spec.name, spec.n, spec.driven_joints, [m.at_kinetic for m in spec.masses]
('chain-4', 4, (1,), [0.5, 0.5, 0.5, 1.0])
"""

from __future__ import annotations

import argparse
import sys

from beetleleg_gen.derive.spec import Spec, parse_spec

__all__ = ["chain_spec_text", "chain_spec", "measure", "main"]


def chain_spec_text(n: int) -> str:
    """TOML text of an ``n``-link chain (``n >= 2``): see the module docstring."""
    parts = [f'[model]\nname = "chain-{n}"\ntitle = "{n}-link chain"\nsource = "beetleleg_gen.derive.scaling"\n'
             "gravity_cm_s2 = 981.0\n"]
    for i in range(n):
        parts.append(f'[[joint]]\nname = "j{i + 1}"\ncoordinate = "theta{i + 1}"\n'
                     f'offset_deg = {180.0 if i == 1 else 0.0}\nmode = "{"driven" if i == 1 else "free"}"\n'
                     "limits_deg = [-170.0, 170.0]\n")
    for i in range(n):
        parts.append(f'[[link]]\nname = "link{i + 1}"\nlength_mm = {5.0 + i}\n')
    for i in range(n):
        parts.append(f'[[mass]]\nname = "mass{i + 1}"\nlink = "link{i + 1}"\nmass_g = {0.1 * (i + 1):.1f}\n'
                     f"at = {0.5 if i < n - 1 else 1.0}\n")
    parts.append(f'[body]\npoint = "mass{n}"\nmin_height_mm = 0.0\n')
    aligned = ", ".join(f'"link{i + 1}"' for i in range(2, n))
    parts.append(f'[initial]\nknee = "above"\naligned_links = [{aligned}]\n')
    return "\n".join(parts)


def chain_spec(n: int) -> Spec:
    """The validated spec of :func:`chain_spec_text`."""
    return parse_spec(chain_spec_text(n), f"<chain-{n}>")


def measure(n: int) -> dict:
    """Seconds per stage of :func:`~beetleleg_gen.derive.pipeline.derive_checked` for ``chain_spec(n)``."""
    from beetleleg_gen.derive.pipeline import derive_checked

    _, report = derive_checked(chain_spec(n))
    return report.seconds


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m beetleleg_gen.derive.scaling", description=__doc__.splitlines()[0])
    ap.add_argument("n", nargs="*", type=int, default=list(range(3, 13)), help="link counts (default 3..12)")
    args = ap.parse_args(argv)
    print(f"{'n':>3} {'derive s':>9} {'check s':>8} {'render s':>9} {'energy s':>9} {'total s':>8}")
    for n in args.n:
        s = measure(n)
        print(f"{n:>3} {s['derive']:>9.2f} {s['check']:>8.2f} {s['render']:>9.2f} {s['energy']:>9.2f} "
              f"{sum(s.values()):>8.2f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
