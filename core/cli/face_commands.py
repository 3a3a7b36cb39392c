"""`showface features detect` and `showface ftf learn|apply`: features and FTFs from the shell.

Feature inputs are features.json files or IMM .asf landmark files (read with core.face.imm).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from core.errors import ShowFaceError


def _read_features(path: str):
    from core.face.features import FaceFeatures
    p = Path(path)
    if p.suffix.lower() == ".asf":
        from core.face.imm import load_asf
        size = (640, 480)
        jpg = p.with_suffix(".jpg")
        if jpg.exists():
            import cv2
            img = cv2.imread(str(jpg))
            if img is not None:
                size = (img.shape[1], img.shape[0])
        return load_asf(p, size=size, estimate=True)
    return FaceFeatures.load(p)


def _read_image(path: str):
    import cv2
    img = cv2.imread(str(path), cv2.IMREAD_COLOR) if Path(path).is_file() else None
    if img is None:
        raise ShowFaceError("cannot read the image (missing, or not an image file)", file=path)
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def _write_image(path: str, rgb) -> None:
    import cv2
    from core.atomic import atomic_path
    if Path(path).suffix.lower() not in (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff"):
        raise ShowFaceError("unknown image type for the output", file=path, hint="use .png or .jpg")
    with atomic_path(path) as tmp:
        if not cv2.imwrite(str(tmp), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)):
            raise ShowFaceError("cannot write the image", file=path)


def _detect(args) -> int:
    from core.face.detect import detect_features
    features = detect_features(args.photo, estimate=not args.no_estimate)
    features.save(args.output)
    print(f"{args.output}: {len(features.lines)} lines, {len(features.points)} points "
          f"(a first guess: check and correct it in the studio)")
    return 0


def _fraction(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"{text!r} is not a fraction between 0 and 1")
    return value


def _learn(args) -> int:
    from core.face import ftf
    files = args.pairs
    if len(files) < 2 or len(files) % 2:
        raise ShowFaceError(f"give SRC DST pairs: got {len(files)} file(s)",
                            hint="showface ftf learn neutral.json smile.json [SRC DST …] -o smile.json")
    pairs = [(_read_features(a), _read_features(b)) for a, b in zip(files[::2], files[1::2])]
    mirrored = None
    if args.mirrored:
        m = args.mirrored
        if len(m) % 2:
            raise ShowFaceError("--mirrored takes SRC DST pairs", hint="--mirrored a.json b.json")
        mirrored = [(_read_features(a), _read_features(b)) for a, b in zip(m[::2], m[1::2])]
    state = args.state or Path(args.output).stem
    result = ftf.learn(pairs, state, from_state=args.from_state,
                       rigid=None if args.no_rigid else "similarity", scaling=args.scaling,
                       combine=args.combine,
                       models=([args.model] * len(pairs) if args.model
                               else [Path(a).stem for a in files[::2]]),
                       mirrored_pairs=mirrored, lip_shape=args.lip_shape)
    ftf.save(result, args.output)
    print(f"{args.output}: FTF {args.from_state} -> {state} from {len(pairs)} model pair(s)"
          + (f" and {len(mirrored)} mirrored" if mirrored else ""))
    return 0


def _apply(args) -> int:
    from core.face import ftf
    if not args.output and not args.features_out:
        raise ShowFaceError("nothing to write", hint="give -o out.png and/or --features-out out.json")
    transform = ftf.load(args.ftf)
    base = _read_features(args.features)
    moved = ftf.apply(transform, base, args.amount)
    if args.features_out:
        moved.save(args.features_out)
    if args.output:
        image = _read_image(args.image) if args.image else None
        if image is None:
            raise ShowFaceError("an output image needs --image base.jpg")
        try:
            from core.face.warp import warp_image
        except ImportError:
            raise ShowFaceError("the FIX warp (core.face.warp) is not available in this build",
                                hint="use --features-out only") from None
        _write_image(args.output, warp_image(image, base, moved))
    written = [p for p in (args.output, args.features_out) if p]
    print(f"{', '.join(written)}: {transform.state} at {args.amount:g}")
    return 0


def _amount(text: str) -> float:
    import argparse
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, not {text!r}") from None
    if not -2.0 <= value <= 2.0:
        raise argparse.ArgumentTypeError(f"{value:g} is out of range: use 0 (none) .. 1 (all)")
    return value


def register(sub) -> None:
    from core.face.ftf import SCALINGS
    feats = sub.add_parser("features", help="feature lines of a photo")
    fsub = feats.add_subparsers(dest="features_command", metavar="ACTION")
    det = fsub.add_parser("detect", help="automatic first guess of the features (needs showface[detect])")
    det.add_argument("photo")
    det.add_argument("-o", "--output", required=True, help="features.json to write")
    det.add_argument("--no-estimate", action="store_true",
                     help="only what the detector sees (no estimated head top, hair line, points)")
    det.set_defaults(func=_detect)
    feats.set_defaults(func=lambda a: (feats.print_help(sys.stderr), 2)[1])

    f = sub.add_parser("ftf", help="feature translation functions: learn and apply")
    fs = f.add_subparsers(dest="ftf_command", metavar="ACTION")
    learn = fs.add_parser("learn", help="an FTF from (source, destination) model feature pairs")
    learn.add_argument("pairs", nargs="+", metavar="SRC DST",
                       help="features.json or IMM .asf files, source then destination, per model")
    learn.add_argument("-o", "--output", required=True, help="ftf.json to write")
    learn.add_argument("--state", help="destination state, e.g. expr:smile, viseme:A, head:yaw+30 "
                       "(default: the output file's name)")
    learn.add_argument("--from-state", default="neutral")
    learn.add_argument("--combine", choices=("trimmed", "median", "mean"), default="trimmed")
    learn.add_argument("--scaling", choices=SCALINGS, default="proportions")
    learn.add_argument("--no-rigid", action="store_true",
                       help="keep the model's head motion between its photos (not recommended)")
    learn.add_argument("--mirrored", nargs="+", metavar="SRC DST",
                       help="pairs of the mirror-image action (e.g. the other head turn)")
    learn.add_argument("--model", metavar="NAME",
                       help="all pairs show this one model person (e.g. two neutral photos)")
    learn.add_argument("--lip-shape", type=_fraction, metavar="FRACTION",
                       help="how much of the lips' own shape change and parting to keep "
                       "(default 0.5 for an expression of one model person, else 1)")
    learn.set_defaults(func=_learn)
    app = fs.add_parser("apply", help="apply an FTF to a base photo and its features")
    app.add_argument("ftf")
    app.add_argument("--image", help="the base photo")
    app.add_argument("--features", required=True, help="the base photo's features.json (or .asf)")
    app.add_argument("--amount", type=_amount, default=1.0)
    app.add_argument("-o", "--output", help="transformed image to write (.png, .jpg)")
    app.add_argument("--features-out", help="transformed features.json to write")
    app.set_defaults(func=_apply)
    f.set_defaults(func=lambda a: (f.print_help(sys.stderr), 2)[1])
