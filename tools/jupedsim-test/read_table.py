"""Reads a crowdfit CSV the way a script would, with pandas' defaults, and checks that ids
and targets come back as text that matches.

    python read_table.py FITTED.csv

Prints one JSON object; exits 1 with a message when a column is read as numbers or a
target names no one present at its frame.
"""
import json
import sys

import pandas

t = pandas.read_csv(sys.argv[1])
for column in ("id", "target"):
    if pandas.api.types.is_numeric_dtype(t[column]):
        sys.exit(f"`{column}` read as {t[column].dtype}, not text")
present = set(zip(t.frame, t.id))
aimed = t[t.target.notna()]
# A target is a person or a POI; people must be present at that frame.
people = set(t.id)
missing = [
    (f, x) for f, x in zip(aimed.frame, aimed.target) if x in people and (f, x) not in present
]
if missing:
    sys.exit(f"{len(missing)} targets name no one present, first {missing[0]}")
print(json.dumps({
    "rows": len(t),
    "id_dtype": str(t.id.dtype),
    "target_dtype": str(t.target.dtype),
    "targets": len(aimed),
    "targets_naming_people": int(aimed.target.isin(people).sum()),
}))
