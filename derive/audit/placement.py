"""Mass-placement forensics: under which placement of m1, m2 do the printed items follow?

Each of m1, m2 sits at the centre or the end of its link, separately in the
kinetic energy K and the potential energy P (:data:`~.derivation.ALL_PLACEMENTS`,
16 in all). :func:`matching_placements` names the other placements under
which a mismatched direct item matches the derivation (the ``assumption``
verdict); :func:`placement_forensics` asks it of the final coefficients as a
whole, by group (mass matrix, rate terms, gravity).

Examples
--------
>>> from beetleleg_gen.derive.thesis import by_id, load_printed
>>> found = matching_placements(by_id(load_printed())["5.11:a1"])   # a mass-matrix entry: P plays no part
>>> len(found), all(p.startswith("m1 K: end, ") and "m2 K: centre" in p for p in found)
(4, True)
"""

from __future__ import annotations

from beetleleg_gen.derive.audit.compare import compare, numeric_equal
from beetleleg_gen.derive.audit.counterparts import direct_counterpart
from beetleleg_gen.derive.audit.derivation import ALL_PLACEMENTS, STATED, derivation
from beetleleg_gen.derive.thesis import PrintedItem, load_printed

__all__ = ["COEFFICIENT_GROUPS", "matching_placements", "placement_forensics"]


def _three_link_ids(columns) -> list[str]:
    return [f"{eq}:{row}{i}" for eq, row in (("5.11", "a"), ("5.12", "b"), ("5.13", "c")) for i in columns]


#: model -> group -> the ids of the printed final coefficients in it
COEFFICIENT_GROUPS = {
    "two-link": {"mass_matrix": ["4.9:D11", "4.9:D12", "4.13:D22"],
                 "rates": ["4.9:D122", "4.9:D112", "4.13:D211"],
                 "gravity": ["4.9:D1", "4.13:D2"]},
    "three-link": {"mass_matrix": _three_link_ids((1, 2, 3)),
                   "rates": _three_link_ids(range(4, 10)),
                   "gravity": ["5.11:a10", "5.12:b10", "5.13:c10"]},
}


def matching_placements(item: PrintedItem) -> list[str]:
    """The placements other than the stated one under which a direct item matches.

    Returns
    -------
    list of str
        :meth:`~.derivation.Placement.describe` of each, in the order of ``ALL_PLACEMENTS``.
    """
    matches = []
    for pl in ALL_PLACEMENTS:
        if pl == STATED[item.model]:
            continue
        value, _ = direct_counterpart(item, derivation(item.model, pl))
        if value is not None and compare(item.sympy_expr(), value)["match"]:
            matches.append(pl.describe())
    return matches


def placement_forensics(items=None) -> dict:
    """Which placement(s) of m1, m2 the printed final coefficients follow.

    Parameters
    ----------
    items : list of PrintedItem, optional
        Defaults to :func:`derive.thesis.load_printed`; must hold every id of
        :data:`COEFFICIENT_GROUPS`.

    Returns
    -------
    dict
        model -> {"all": [placements matching every coefficient],
        "mass_matrix": [...], "gravity": [...], "rates": [...]}.
    """
    items = items if items is not None else load_printed()
    byid = {i.id: i for i in items}
    out = {}
    for model, gr in COEFFICIENT_GROUPS.items():
        res = {g: [] for g in gr}
        res["all"] = []
        for pl in ALL_PLACEMENTS:
            d = derivation(model, pl)
            ok_all = True
            for g, ids in gr.items():
                ok = all(numeric_equal(byid[i].sympy_expr(), d.coefficients[byid[i].name]) for i in ids)
                if ok:
                    res[g].append(pl.describe())
                ok_all &= ok
            if ok_all:
                res["all"].append(pl.describe())
        out[model] = res
    return out
