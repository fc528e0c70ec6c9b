"""Audit the thesis's printed algebra against the project's own derivation.

For every item of :func:`derive.thesis.load_printed` the audit builds the
DERIVED counterpart from :class:`derive.chain.Chain` and
:class:`derive.equations.EquationsOfMotion` of the item's model (stated
geometry), compares the two exactly (sympy) and numerically (random points),
and classifies a mismatch:

``correct``
    printed == derived.
``assumption``
    mismatch, but it matches the derivation under another mass placement
    (m1, m2 each at the centre or the end of its link, separately in the
    kinetic and the potential energy); the placement is named.
``undecidable`` / ``ocr``
    mismatch on an item whose OCR is damaged or ambiguous and whose note
    offers an alternative reading (``undecidable``) or says the text is lost
    while every printed term is a derived term (``ocr``).
``propagates`` / ``slip``
    author error; ``propagates`` when a later item that ``depends`` on it is
    wrong with the printed value and right with the derived one.
``not_compared``
    no derived counterpart is built for the item (the reason is given).

One module per idea, in the order the audit runs:

=================  ==========================================================
``notation``       the thesis's coefficient names and how they make M, C, G
``derivation``     our derivation under a mass placement, in the thesis's symbols
``solved``         the correct solution of M qdd + C + G = T, coefficients as symbols
``counterparts``   the derived counterpart of a printed item
``compare``        printed against derived, exactly and numerically
``pose``           the initial pose (A.1/A.2), checked numerically
``placement``      mass-placement forensics (the ``assumption`` verdict)
``ocr``            OCR damage against author error (alternative readings)
``verdicts``       the verdict rules and the propagation of errors
``structural``     symmetry / Christoffel / gradient checks on the printed coefficients
``engine``         every item audited: :func:`audit_items`, :func:`run_audit`
``consequences``   Tables 7.1-7.3 run with the printed coefficients (the runtime)
``render``         ``audit.md`` and ``audit.json``
``cli``            ``python -m beetleleg_gen.audit --out DIR``
=================  ==========================================================

Levels of comparison
--------------------
Direct items (positions ... coefficients) are compared as expressions in the
angles and rates. Items built from coefficients by symbol (``T_i = ...``
rows) are evaluated with the derived coefficients substituted. Items built
from *solved* coefficients (ch. 4 C, C_i, E, E_i; A.3/A.4 det, A_ij, A_i,
B_i, C_i, G_i and the theta-ddot equations) are compared exactly with the
coefficients a1..c10 (D11..D2) kept as symbols -- the printed formula with
the correct values of the solved coefficients it depends on, against the
correct solution of M qdd + C + G = T -- and numerically with the derived
coefficient values substituted.

Examples
--------
>>> from beetleleg_gen.derive.audit import ENGINE_VERDICTS, STATED
>>> len(ENGINE_VERDICTS), STATED["two-link"].describe()
(7, 'm1 K: end, m1 P: end, m2 K: end, m2 P: end')
>>> result = run_audit()                                   # doctest: +SKIP
>>> result["counts"]["correct"] > 150                      # doctest: +SKIP
True
"""

from __future__ import annotations

from beetleleg_gen.derive.audit.cli import main
from beetleleg_gen.derive.audit.compare import compare
from beetleleg_gen.derive.audit.consequences import consequences
from beetleleg_gen.derive.audit.derivation import ALL_PLACEMENTS, STATED, Derivation, Placement
from beetleleg_gen.derive.audit.engine import audit_items, run_audit
from beetleleg_gen.derive.audit.placement import placement_forensics
from beetleleg_gen.derive.audit.render import render_markdown
from beetleleg_gen.derive.audit.structural import structural_checks_printed
from beetleleg_gen.derive.audit.verdicts import ENGINE_VERDICTS, VERDICTS

__all__ = [
    "ALL_PLACEMENTS",
    "ENGINE_VERDICTS",
    "STATED",
    "VERDICTS",
    "Derivation",
    "Placement",
    "audit_items",
    "compare",
    "consequences",
    "main",
    "placement_forensics",
    "render_markdown",
    "run_audit",
    "structural_checks_printed",
]
