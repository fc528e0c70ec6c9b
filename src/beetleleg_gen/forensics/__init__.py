"""Forensic reproduction: which implementation choices produced the thesis's tables?

The text-faithful models do not reproduce Tables 6.1 and 7.1 of Mallysetty
(1992) to their printed digits. This package states *discrete, documented*
alternatives to the text -- of the model (mass values, the printed mass
placement), of the integration (fixed RK4 step h, stop detected on the step
grid, the degree-to-radian factor of the joint limits) and of the measurement
(which point's travel, how often outputs were recorded and whether the
stopping step was written, how the two-link program wrote its positions) --
runs every combination within a budget against the published rows of Tables
6.1, 7.1 and 7.3, and ranks them by how many printed cells they reproduce *to
the printed digit*: a value matches a printed ``52.6`` when it lies in
``[52.55, 52.65)`` (:func:`rounds_to`).

No hypothesis has a continuous parameter: every property takes one of a few
values, each with a one-line rationale a reader can check against the thesis.
Two fits are reported as identification evidence only, and say so
(:func:`output_length_profile`, :func:`theta2_limit_profile`).

One module per idea:

* :mod:`~beetleleg_gen.forensics.hypotheses` -- the catalogue as data: each property one
  :class:`Option` list in :data:`PROPERTIES`; a :class:`Hypothesis` picks one option per property and
  maps onto the run options of :func:`beetleleg_gen.batch.run_batch` (model name, ``params``
  overrides, ``step_ms``, ``event_mode``, ``limits_deg``);
* :mod:`~beetleleg_gen.forensics.matching` -- the published cells: printed digits, :func:`rounds_to`,
  row keys, which rows are scored and which are held out;
* :mod:`~beetleleg_gen.forensics.emulation` -- running a hypothesis (:func:`evaluate`): batch runs,
  recorded trajectories (``record_ms``, ``record_stop``, ``time_from``: :func:`record_index`), the
  two-link program's ways of writing positions (``two_link_output``: :func:`two_link_positions`);
* :mod:`~beetleleg_gen.forensics.search` -- :func:`score`, :func:`grid`, :func:`search`,
  :func:`neighbourhood`, :func:`split_half_check`, :func:`predictions`, :func:`prediction_spread`,
  :func:`validation`;
* :mod:`~beetleleg_gen.forensics.fits` -- the two fitted profiles;
* :mod:`~beetleleg_gen.forensics.report` -- ``forensics.md`` and ``forensics.json``;
* :mod:`~beetleleg_gen.forensics.study` -- :func:`run`, the whole study step by step;
* :mod:`~beetleleg_gen.forensics.cli` -- the command line (:func:`main`);
* :mod:`~beetleleg_gen.forensics.runtime` -- every call into the runtime and the generated modules
  (runs, result fields, trajectory columns, kinematics), so the kernel interface changes in one place.

Nothing here changes a module's state: parameters go through ``Model.params(overrides)`` (a copy)
and stops through ``Model.stop_settings`` (a copy); the text-faithful model stays the default
everywhere else.

``python -m beetleleg_gen.forensics [--out DIR] [--budget N]`` writes
``DIR/forensics.md`` and ``DIR/forensics.json`` (default ``out/forensics``);
``--hypothesis NAME --case MODEL,X_MM,Y_MM,T2[,T_F]`` (repeatable) prints what
that hypothesis gives for any case, as JSON, without the search (``NAME`` as
the report prints it, ``text``, or ``best``).

Examples
--------
>>> rounds_to(52.6049, 52.6, 1), rounds_to(52.65, 52.6, 1), rounds_to(52.55, 52.6, 1)
(True, False, True)
>>> BASELINE.name
'text'
"""

from beetleleg_gen.forensics.cli import main, parse_case, run_cases
from beetleleg_gen.forensics.emulation import evaluate, record_index, row_trace, two_link_positions
from beetleleg_gen.forensics.fits import output_length_profile, theta2_limit_profile
from beetleleg_gen.forensics.hypotheses import (BASELINE, GRID_PROPERTIES, PROPERTIES, RECORD_ONLY,
                                                TRAJECTORY_PROPERTIES, Hypothesis, Option, limits_as_converted,
                                                option_labelled, steps_per_record)
from beetleleg_gen.forensics.matching import (COLUMNS, PREDICTED_TABLES, SCORED_TABLES, held_out_rows,
                                              printed_decimals, published_rows, rounded, rounds_to, row_key)
from beetleleg_gen.forensics.report import findings, json_result, render_markdown
from beetleleg_gen.forensics.search import (DEFAULT_BUDGET, grid, neighbourhood, prediction_spread, predictions,
                                            rank_key, score, search, split_half_check, split_halves, validation)
from beetleleg_gen.forensics.study import run

__all__ = ["Option", "Hypothesis", "PROPERTIES", "RECORD_ONLY", "TRAJECTORY_PROPERTIES", "GRID_PROPERTIES", "BASELINE",
           "option_labelled", "steps_per_record", "limits_as_converted",
           "SCORED_TABLES", "PREDICTED_TABLES", "COLUMNS", "rounds_to", "printed_decimals", "row_key", "published_rows",
           "held_out_rows", "rounded",
           "evaluate", "record_index", "two_link_positions", "row_trace",
           "DEFAULT_BUDGET", "score", "rank_key", "grid", "search", "neighbourhood", "split_halves", "split_half_check",
           "prediction_spread", "predictions", "validation",
           "output_length_profile", "theta2_limit_profile",
           "render_markdown", "findings", "json_result", "run", "parse_case", "run_cases", "main"]
