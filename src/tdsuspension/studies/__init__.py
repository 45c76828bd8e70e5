"""Design studies: sweeps and Monte Carlo populations of vehicles, roads and controllers,
run in chunks on Dask, stored as a Parquet table (``docs/studies.md``).

:func:`read_study` / :func:`parse_study` read a study file, :func:`run_study` runs it and
returns a ``pandas.DataFrame`` (:func:`execute` also says what it did), :func:`read_table`
reads a study directory, and :mod:`.report` draws what an engineer looks at.
"""

from .cases import Member, case_count, members
from .execution import StudyRun, execute, run_study
from .spec import FORMAT, ControllerSpec, Factor, Study, parse_study, read_study
from .storage import read_table

__all__ = ["FORMAT", "Study", "Factor", "ControllerSpec", "Member", "read_study", "parse_study", "members",
           "case_count", "execute", "run_study", "StudyRun", "read_table"]
