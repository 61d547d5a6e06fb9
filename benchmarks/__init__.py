"""Performance benchmarks of flexmodal: ``flexmodal bench`` and the work-precision study.

Modules
-------
``stats``
    Timing statistics (min, median) and small helpers.
``machine``
    Where the numbers came from: platform, CPU, versions, git commit.
``cases``
    The benchmark cases (what is timed, how often, against which target).
``runner``
    Runs cases, checks targets, writes the JSON report.
``work_precision``
    Error-vs-wall-time and wall-time-vs-N studies and their figures for ``docs/performance.md``.
"""
