"""Runs every SQL statement of the ```sql blocks in sweeps/README.md with DuckDB against the
freshly written out/ folder: the documented queries must work, and return rows, on the files
lbsweep writes."""
import pathlib
import re
import sys

import duckdb

text = pathlib.Path("sweeps/README.md").read_text()
blocks = re.findall(r"```sql\n(.*?)```", text, re.S)
statements = [s.strip() for b in blocks for s in b.split(";") if s.strip() and not all(l.strip().startswith("--") for l in s.strip().splitlines())]
if not statements:
    sys.exit("no SQL statements found in sweeps/README.md")
failed = 0
for s in statements:
    try:
        rows = duckdb.sql(s).fetchall()
        if not rows:
            raise RuntimeError("no rows")
        print(f"ok ({len(rows)} rows): {s.splitlines()[-1][:90]}")
    except Exception as e:  # report every failing statement, then fail
        failed += 1
        print(f"FAILED: {s}\n  {e}")
print(f"duckdb: {len(statements) - failed} passed, {failed} failed")
sys.exit(1 if failed else 0)
