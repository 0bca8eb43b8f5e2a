"""Studies: many cases of a scenario run on Dask, resumable, in one table (``hri sweep``).

:mod:`~hri_formal.study.spec` reads a study file and expands it into cases;
:mod:`~hri_formal.study.cases` runs one case; :mod:`~hri_formal.study.run` runs them all on
a Dask cluster and writes ``results.csv`` (+ ``results.parquet``) and the summary plots.
"""

from hri_formal.study.cases import mission_metrics, run_case
from hri_formal.study.run import StudyRun, results_table, run_study, write_results
from hri_formal.study.spec import Case, Study, load_study, study_from_dict

__all__ = [
    "Case",
    "Study",
    "StudyRun",
    "load_study",
    "study_from_dict",
    "run_case",
    "mission_metrics",
    "run_study",
    "results_table",
    "write_results",
]
