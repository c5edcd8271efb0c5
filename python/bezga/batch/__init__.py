"""Many queries at once: ``bezga batch QUERIES --config SETTINGS.toml --out DIR`` (docs/batch.md).

- bezga.batch.queries: reading the queries table (CSV or Parquet) and checking its shape;
- bezga.batch.plan: one query planned into one result row (the function every engine runs);
- bezga.batch.engines: in process, a process pool (the local default) or Ray tasks;
- bezga.batch.journal: the append-only journal that makes a batch resumable, and results.parquet;
- bezga.batch.progress: the progress bar;
- bezga.batch.run: ``run_batch``, tying them together.
"""

from .engines import ENGINES, make_engine
from .journal import JOURNAL, RESULTS, result_schema
from .plan import REDUNDANCY_FIELDS, RESULT_FIELDS, SEVEN_JOINT_RESULT_FIELDS, BatchSettings, plan_query
from .queries import Query, QueryTableError, read_queries
from .run import BatchRun, run_batch

__all__ = [
    "ENGINES",
    "JOURNAL",
    "RESULTS",
    "REDUNDANCY_FIELDS",
    "RESULT_FIELDS",
    "SEVEN_JOINT_RESULT_FIELDS",
    "BatchRun",
    "BatchSettings",
    "Query",
    "QueryTableError",
    "make_engine",
    "plan_query",
    "read_queries",
    "result_schema",
    "run_batch",
]
