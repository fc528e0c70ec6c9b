"""``python -m beetleleg_gen.sweep``: sweeps, torque tuning and the thesis's tables and figures.

Two ways to run it:

*The thesis study* (no grid options): both models; every row of the thesis's
Tables 6.1, 7.1, 7.2 and 7.3 (the 9 positions of ch. 2, the 8 extra positions
of Table 7.2 for the three-link model, the torques the tables list, the
friction series of Table 7.3); the zero-ytravel torque tuned at every
position; fine T2 curves for Figures 6.1-6.6 and 7.2-7.7; the summary grids
of Tables 6.2-6.4 and 7.4-7.6; a Markdown report putting every thesis row
beside ours with the differences.

*A custom sweep*: ``--x-mm`` and ``--y-mm`` grids with ``--torque`` values
and/or ``--tune``, for any models and friction torques; with ``--tune`` over a
fine grid, heat maps of xtravel, tuned T2 and unit-T2.

All runs go through the compiled batch and tuning kernels (parallel over
cores), each with the one :class:`~beetleleg_gen.settings.RunSettings` made
from the command line; results do not depend on the thread count. The output
folder is written atomically, ``manifest.json`` last; the same inputs give the
same bytes. Wall time and runs per second are printed, not written to files.

The modules, in the order a sweep uses them
-------------------------------------------
:mod:`~beetleleg_gen.sweep.cli` (and ``__main__``)
    the options, their checks, one run from arguments to an output folder;
:mod:`~beetleleg_gen.sweep.values`
    the options' values: grids, models, formats, the tuning range, ``--trajectory``;
:mod:`~beetleleg_gen.sweep.progress`
    the progress bars (:mod:`beetleleg_gen.progress`, tqdm) and the count of runs;
:mod:`~beetleleg_gen.sweep.thesis`
    the thesis's facts (tables, figures, tuned positions) and its study;
:mod:`~beetleleg_gen.sweep.custom`
    a custom sweep's grid and its runs;
:mod:`~beetleleg_gen.sweep.trajectory`
    one run with its trajectory and the leg's poses (both kinds of study);
:mod:`~beetleleg_gen.sweep.rows`
    batch and tuning results as rows, and the CSVs' columns;
:mod:`~beetleleg_gen.sweep.writing`
    CSVs, figures, ``report.md`` and ``results.json`` into the output folder.

Examples
--------
>>> from beetleleg_gen import sweep
>>> sweep.parse_values("--x-mm", "4:14:2")
array([ 4.,  6.,  8., 10., 12., 14.])
>>> sweep.parse_values("--torque", "1400,1300")
array([1300., 1400.])
"""

from beetleleg_gen import plots, report  # noqa: F401 - as before the split: sweep.report, sweep.plots
from beetleleg_gen.sweep.cli import DEFAULT_OUT, EPILOG, MAX_CASES, PROG, TOOL, build_parser, main, warm_up
from beetleleg_gen.sweep.custom import CustomGrid, custom_sweep
from beetleleg_gen.sweep.progress import Counter, Progress
from beetleleg_gen.sweep.rows import (BRACKET_COLUMNS, CURVE_COLUMNS, RUN_COLUMNS, THESIS_COLUMNS, TUNED_COLUMNS,
                                      run_rows, tune_runs, tuned_rows)
from beetleleg_gen.sweep.thesis import (FIGURE_TITLES, FIGURES, TABLES_OF_MODEL, TUNE_TABLES, friction_series,
                                        thesis_curves, thesis_study, thesis_tables, thesis_tuned)
from beetleleg_gen.sweep.trajectory import trajectory_run
from beetleleg_gen.sweep.values import (FORMATS, MAX_VALUES, parse_formats, parse_models, parse_range,
                                        parse_trajectory, parse_values)
from beetleleg_gen.sweep.writing import map_grid, write_custom, write_thesis

__all__ = ["parse_values", "parse_models", "parse_formats", "parse_range", "parse_trajectory", "thesis_study",
           "thesis_tables", "thesis_tuned", "thesis_curves", "friction_series", "custom_sweep", "CustomGrid",
           "trajectory_run", "run_rows", "tuned_rows", "tune_runs", "write_thesis", "write_custom", "map_grid",
           "warm_up", "build_parser", "main", "Progress", "Counter", "PROG", "TOOL", "DEFAULT_OUT", "EPILOG",
           "FORMATS", "MAX_VALUES", "MAX_CASES", "RUN_COLUMNS", "THESIS_COLUMNS", "TUNED_COLUMNS", "BRACKET_COLUMNS",
           "CURVE_COLUMNS", "FIGURES", "FIGURE_TITLES", "TABLES_OF_MODEL", "TUNE_TABLES"]
