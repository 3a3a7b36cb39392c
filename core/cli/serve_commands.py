"""`showface serve [--host 127.0.0.1] [--port 8765] -c CHARACTER [--size 256]`: a local web
page and JavaScript player (core.serve) that plays FML stories sent as text. Ctrl-C stops it."""
from __future__ import annotations

import signal
import sys
import threading

from core.errors import ShowFaceError


def _serve(args) -> int:
    from core.character import load_character
    from core.serve.protocol import Limits
    from core.serve.server import ShowFaceServer, is_loopback

    if not 0 <= args.port <= 65535:
        raise ShowFaceError(f"--port {args.port}: must be between 0 and 65535")
    if not 16 <= args.size <= 1024:
        raise ShowFaceError(f"--size {args.size}: must be between 16 and 1024 pixels")
    if not 1 <= args.max_kib <= 4096:
        raise ShowFaceError(f"--max-kib {args.max_kib}: must be between 1 and 4096")
    character = load_character(args.character)
    limits = Limits(max_fml_bytes=args.max_kib * 1024)
    stop = threading.Event()
    # Ctrl-C or a TERM sets the event, whenever it comes, so the server always stops cleanly
    main = threading.current_thread() is threading.main_thread()   # (in-process calls: no signals)
    previous = {sig: signal.signal(sig, lambda *_: stop.set())
                for sig in (signal.SIGINT, signal.SIGTERM)} if main else {}
    try:
        server = ShowFaceServer(character, host=args.host, port=args.port, size=args.size,
                                generator=args.generator, limits=limits,
                                allow_origins=tuple(args.allow_origin or ())).start()
        try:
            if not is_loopback(args.host):
                print(f"showface: warning: listening on {args.host}, not only this machine: anyone "
                      "who can reach it can play stories with this character", file=sys.stderr)
            print(f"ShowFace player for {character.name!r} at {server.url} (Ctrl-C stops)",
                  file=sys.stderr, flush=True)
            stop.wait()
        finally:
            server.stop()
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    return 0


def register(sub) -> None:
    p = sub.add_parser("serve", help="a local web page and JavaScript player for FML stories")
    p.add_argument("-c", "--character", required=True,
                   help="a character folder or the name of a bundled one (demo); the only one used")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to listen on (default 127.0.0.1: this machine only)")
    p.add_argument("--port", type=int, default=8765, help="port (0: any free one; default 8765)")
    p.add_argument("--size", type=int, default=256, help="the longer side of the frames in pixels")
    p.add_argument("--generator", default="fix", help="video kernel: fix (default) or morph")
    p.add_argument("--max-kib", type=int, default=256,
                   help="the largest FML document accepted, in KiB (default 256)")
    p.add_argument("--allow-origin", action="append", metavar="URL",
                   help="let pages of this other site (e.g. https://example.org) use the player; "
                        "repeatable (default: only the server's own page)")
    p.set_defaults(func=_serve)
