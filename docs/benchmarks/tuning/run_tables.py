"""Reading a `mesogeo run` folder's Parquet tables for the scripts beside this one."""

import os
import sys

import pyarrow.parquet as pq


def read(run, *tables):
    """The tables of RUN_DIR as column dicts, or a clear exit when one is missing."""
    for table in tables:
        if not os.path.isfile(f"{run}/{table}.parquet"):
            sys.exit(f"{run}: no {table}.parquet (a `mesogeo run` folder whose "
                     f"output.tables include {' and '.join(tables)})")
    return [pq.read_table(f"{run}/{t}.parquet").to_pydict() for t in tables]
