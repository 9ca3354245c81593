#!/usr/bin/env python
"""Write the JSON Schema of gaitc's JSON documents into docs/schema/ from the pydantic models.

    python scripts/schema.py            # (re)write docs/schema/<name>.schema.json
    python scripts/schema.py --check    # exit 1 and list the files that differ

The models are `gaitdsl/document.py`; `tests/test_schema.py` checks that the committed files
are what this script writes.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # this checkout's gaitdsl, wherever the script is run from

from gaitdsl.document import SCHEMAS, schema_text  # noqa: E402  (after the path above)

OUT = ROOT / "docs" / "schema"


def generate() -> dict[str, str]:
    """{file name: text} for every document model, in sorted order."""
    return {f"{stem}.schema.json": schema_text(SCHEMAS[stem]) for stem in sorted(SCHEMAS)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare with docs/schema/ instead of writing")
    args = ap.parse_args(argv)
    files = generate()
    if args.check:
        stale = [n for n, text in files.items()
                 if not (OUT / n).is_file() or (OUT / n).read_text(encoding="utf-8") != text]
        extra = sorted(p.name for p in OUT.glob("*.schema.json") if p.name not in files)
        for n in stale + extra:
            print(f"differs: docs/schema/{n}")
        return 1 if stale or extra else 0
    OUT.mkdir(parents=True, exist_ok=True)
    for n, text in files.items():
        (OUT / n).write_text(text, encoding="utf-8", newline="\n")
        print(f"wrote docs/schema/{n}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
