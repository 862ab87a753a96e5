"""Runs the documented examples of sweeps/README.md against the freshly written out/quick,
out/quick-basins, out/quick-map and out/orbits-hopf folders: every SQL statement of the ```sql blocks with DuckDB (each must return rows), and
every ```python block (the pyarrow and Polars examples; each must run without error)."""
import pathlib
import re
import sys

import duckdb

text = pathlib.Path("sweeps/README.md").read_text()
failed = 0


def sql_statements():
    blocks = re.findall(r"```sql\n(.*?)```", text, re.S)
    return [s.strip() for b in blocks for s in b.split(";") if s.strip() and not all(l.strip().startswith("--") for l in s.strip().splitlines())]


statements = sql_statements()
python_blocks = re.findall(r"```python\n(.*?)```", text, re.S)
if not statements or not python_blocks:
    sys.exit(f"sweeps/README.md: {len(statements)} SQL statements, {len(python_blocks)} python blocks; expected both")
for s in statements:
    try:
        rows = duckdb.sql(s).fetchall()
        if not rows:
            raise RuntimeError("no rows")
        print(f"ok ({len(rows)} rows): {s.splitlines()[-1][:90]}")
    except Exception as e:  # report every failing statement, then fail
        failed += 1
        print(f"FAILED: {s}\n  {e}")
for n, block in enumerate(python_blocks, 1):
    try:
        exec(compile(block, f"sweeps/README.md python block {n}", "exec"), {"__name__": "__readme__"})
        print(f"ok: python block {n} ({block.splitlines()[0]})")
    except Exception as e:
        failed += 1
        print(f"FAILED: python block {n}:\n{block}\n  {type(e).__name__}: {e}")
total = len(statements) + len(python_blocks)
print(f"readme examples: {total - failed} passed, {failed} failed")
sys.exit(1 if failed else 0)
