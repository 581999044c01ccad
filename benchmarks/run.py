"""`make bench`: run every benchmark module, print a table, write benchmarks/results.json."""

from __future__ import annotations

import importlib
import json
import pkgutil
from pathlib import Path

import benchmarks


def main() -> None:
    results: dict[str, float] = {}
    for mod in sorted(m.name for m in pkgutil.iter_modules(benchmarks.__path__) if m.name.startswith("bench_")):
        module = importlib.import_module(f"benchmarks.{mod}")
        print(f"== {mod}")
        results.update(module.run())
    print(f"\n{'figure':44s} {'value':>14s}")
    for k, v in results.items():
        print(f"{k:44s} {v:14.4g}")
    out = Path(__file__).with_name("results.json")
    out.write_text(json.dumps(results, indent=2) + "\n")
    print(f"\nwrote {out}")


if __name__ == "__main__":
    main()
