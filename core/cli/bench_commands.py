"""`showface bench [NAME] [--json]`: each benchmark is `core.bench.NAME.run(quick) -> dict`,
measuring itself against a baseline in the same run."""
from __future__ import annotations

import importlib
import json
import pkgutil

import core.bench


def available() -> list[str]:
    return sorted(m.name for m in pkgutil.iter_modules(core.bench.__path__) if not m.name.startswith("_"))


def _print_table(name: str, result: dict) -> None:
    print(f"== bench {name}")
    for key, value in result.items():
        if isinstance(value, float):
            value = f"{value:.4g}"
        elif isinstance(value, (dict, list)):
            value = json.dumps(value)
        print(f"  {key:<40} {value}")


def _run(args) -> int:
    names = [args.name] if args.name else available()
    results = {}
    for name in names:
        module = importlib.import_module(f"core.bench.{name}")
        results[name] = module.run(quick=args.quick)
    if args.json:
        print(json.dumps(results[names[0]] if args.name else results, indent=1))
    else:
        for name, result in results.items():
            _print_table(name, result)
    return 0


def register(sub) -> None:
    p = sub.add_parser("bench", help="run the benchmarks (each against its baseline in the same run)")
    p.add_argument("name", nargs="?", choices=available() or None, help="which benchmark (default: all)")
    p.add_argument("--json", action="store_true", help="print the numbers as JSON")
    p.add_argument("--quick", action="store_true", help="fewer repetitions (for tests)")
    p.set_defaults(func=_run)
