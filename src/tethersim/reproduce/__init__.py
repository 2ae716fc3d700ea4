"""The paper's reproduction: which cases to run, the figures drawn from them, the report.

    cache.py     run a scenario, or reuse its result file while the scenario text is unchanged
    figures.py   the paper's figures (FIGURES, make_figures): what to run and what to draw
    report.py    write_report: the reproduction report, put together from the sections below
    sections.py  sections on the figures' runs: Figs. 5, 6, 9, 11, and the runs tables
    retrieval.py the section on a retrieval figure (Figs. 7, 8, 10)
    extra.py     the sections with runs of their own (second integrator, skip-rope survey,
                 He and Powell's alternation)
    numbers.py   the numbers measured on a run for the report, and their formatting

The drawing itself is tethersim.plotting's; the scalar measures are tethersim.analysis's.
Importing this package imports nothing heavy.
"""
