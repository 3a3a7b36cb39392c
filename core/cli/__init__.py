"""The `showface` command. Each group of subcommands lives in its own module with a
`register(subparsers)` that adds its parsers and sets `func` (args -> exit code).

Exit status: 0 done, 2 bad input (a message that names the file and what is wrong), 1 a bug.
"""
from __future__ import annotations

import argparse
import importlib
import os
import sys

from core.errors import ShowFaceError

COMMAND_MODULES = ("fml_commands", "face_commands", "speech_commands", "render_commands",
                   "voice_commands", "bench_commands", "eval_commands", "serve_commands")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="showface",
                                     description="ShowFace: personalized face animation from FML.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(f"core.cli.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except ShowFaceError as exc:
        print(f"showface: {exc.format()}", file=sys.stderr)
        return 2
    except OSError as exc:  # a file that cannot be read or written: the user's to fix, not a bug
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"showface: {where}{exc.strerror or exc} (check the path and its permissions)",
              file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("showface: cancelled", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into e.g. `head`, which stopped reading
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
