"""The ``relume`` command line.

Exit status: 0 on success; 2 on bad input or usage, with one line on stderr
naming the file and what is wrong; 1 only for a bug.
"""

import argparse
import dataclasses
import os
import re
import signal
import sys
import threading

import numpy as np

from .core.errors import InputError, ReportedError
from .core.progress import quiet_libraries
from .face.modes import MODES, mode_params, parse_params
from .site.content import ContentErrors


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(2)


class _Terminated(KeyboardInterrupt):
    """SIGTERM (what ``timeout`` and systemd send), handled like an interrupt."""


def _terminate(signum, frame):
    raise _Terminated()


def main(argv=None):
    args = _parser().parse_args(argv)
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, _terminate)
    try:
        with quiet_libraries():
            _put_back(args)
            return args.run(args) or 0
    except ReportedError as e:
        _say(f"relume: {e}")
        return 2
    except ContentErrors as e:
        lines = str(e).splitlines()
        for line in lines[:MAX_PROBLEMS]:
            _say(line)
        if len(lines) > MAX_PROBLEMS:
            _say(f"{e.path}: ... and {len(lines) - MAX_PROBLEMS} more problems")
        return 2
    except KeyboardInterrupt as e:
        _say("relume: interrupted; nothing was written")
        return 143 if isinstance(e, _Terminated) else 130
    except OSError as e:
        where = f"{e.filename}: " if e.filename else ""
        _say(f"relume: {where}{e.strerror or e}")
        return 2


MAX_LINE = 400  # characters of one message: a path and what is wrong, never a dump
MAX_PROBLEMS = 50  # lines of a collection's problems; the rest are counted


def _say(message):
    """One line on stderr, however long or many-lined the message."""
    line = re.sub(r"\s*[\r\n]+\s*", " ", str(message).strip())
    half = (MAX_LINE - 5) // 2  # the middle goes: the start names the file, the end says what is wrong
    print(line if len(line) <= MAX_LINE else f"{line[:half]} ... {line[-half:]}", file=sys.stderr)


def _put_back(args):
    """A face or site that a killed swap left hidden is put back before the command reads it."""
    from .core.atomic import recover

    for name in ("face", "path", "stack"):
        if isinstance(getattr(args, name, None), str):
            recover(getattr(args, name))


def _parser():
    from .capture.prepare import PrepareOptions
    from .core.bases import BASIS_NAMES
    from .core.encoding import ENCODINGS
    from .core.lights import LIGHT_SETS
    from .face.deepzoom import FORMATS
    from .fit.stack import NON_FINITE
    from .formats.ptmfile import JPEG_QUALITY
    from .make.build import Options
    from .make.quality import CHROMA, TABLE_QUALITY, TILE_QUALITY
    from .synth.capture import SPHERE_STYLES, CaptureOptions
    from .synth.stack import SynthOptions

    p = _Parser(prog="relume", description="Relightable images of coins (RTI).")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    b = sub.add_parser("build", help="fit a stack and write a tiled face")
    b.add_argument("stack", help=".lp light file or a folder holding exactly one; or fitted input: "
                                 "a .rti or .ptm file, or a face folder (Relume's, Relight's)")
    b.add_argument("--out", help="face folder (default: STACK's folder name + '.face')")
    b.add_argument("--basis", choices=["auto", *BASIS_NAMES],
                   help="a basis: 'auto' (the default for a stack; fitted input keeps its own) judges the "
                        "stack at leave-one-out lights and picks a polynomial or rbf; or hemispherical harmonics, "
                        "PTM, the data-driven rbf or bln (principal components, Relight's default)")
    b.add_argument("--planes", type=int, metavar="N",
                   help="components of --basis rbf or bln, a multiple of 3 up to 18 (default: the fewest whose "
                        "fit at the captured lights is within 0.35 dB of the best)")
    b.add_argument("--target-psnr", type=float, metavar="DB",
                   help="for --basis auto: the smallest basis that reaches DB at leave-one-out lights (default: "
                        "none, the smallest within a fraction of a dB of the best, or rbf where all fall short)")
    b.add_argument("--format", choices=("auto",) + FORMATS,
                   help=f"tile image format (default {Options.format}: jpg, or lossless webp for hsh4)")
    b.add_argument("--mask", help="'auto' (default), 'none', or a mask image (non-zero = object)")
    b.add_argument("--tile-size", type=int, help=f"tile size in px (default {Options.tile_size})")
    b.add_argument("--jpeg-quality", type=int, metavar="Q",
                   help=f"relight JPEG tiles' quality, 1-100 (default: chosen per face, from {TILE_QUALITY} ({TABLE_QUALITY} "
                        "for rbf and bln) down to 75, while the relit error stays within 0.1 dB of the fit's)")
    b.add_argument("--jpeg-chroma", choices=CHROMA,
                   help=f"the relight JPEG tiles' chroma: full, or halved each way (default {Options.jpeg_chroma}: "
                        "halved for RGB bases, full for lptm, rbf and bln; relume bench --only storage measures both)")
    b.add_argument("--encoding", choices=ENCODINGS,
                   help=f"how the images encode light, for the normals (default {Options.encoding}: "
                        "from their metadata)")
    b.add_argument("--non-finite", choices=NON_FINITE,
                   help=f"NaN or infinite pixels of float images: stop with an error (default {Options.non_finite}), "
                        "or set them to 0 and say so")
    b.set_defaults(run=_build)

    r = sub.add_parser("render", help="relight a face from its tiles (or a .rti or .ptm file)")
    r.add_argument("face", help="a face folder, or a .rti or .ptm file")
    r.add_argument("--light", nargs=3, type=float, metavar=("LX", "LY", "LZ"), default=(0.0, 0.0, 1.0))
    r.add_argument("-o", "--output", required=True, help="PNG to write")
    r.add_argument("--level", type=int, help="Deep Zoom level (default: full resolution)")
    r.add_argument("--mode", default="relight", choices=MODES)
    r.add_argument("--param", action="append", default=[], metavar="KEY=VALUE", help="a parameter of --mode, "
                   "repeatable (specular: " + ", ".join(f"{k}={v:g}" for k, v in MODES["specular"].params.items()) + ")")
    r.set_defaults(run=_render)

    e = sub.add_parser("export", help="write a face (or a fitted file) as .rti or .ptm, for RTIViewer")
    e.add_argument("face", help="a face folder, or a .rti or .ptm file")
    e.add_argument("-o", "--output", required=True, help="FILE.rti (HSH faces) or FILE.ptm (ptm, lptm faces)")
    e.add_argument("--jpeg", action="store_true", help="JPEG-compressed .ptm planes (PTM_FORMAT_JPEG_RGB/LRGB)")
    e.add_argument("--quality", type=int, default=JPEG_QUALITY,
                   help=f"JPEG quality with --jpeg (default {JPEG_QUALITY})")
    e.set_defaults(run=_export)

    i = sub.add_parser("info", help="what a face (or a .rti or .ptm file) holds")
    i.add_argument("face")
    i.add_argument("--json", action="store_true", help="print the summary as JSON")
    i.set_defaults(run=_info)

    s = sub.add_parser("synth", help="write a synthetic coin stack with ground truth")
    s.add_argument("out")
    s.add_argument("--size", type=int, help=f"px (default {SynthOptions.size}; {CaptureOptions.size} with --spheres)")
    s.add_argument("--lights", type=int, help=f"default {SynthOptions.lights}; {CaptureOptions.lights} with --spheres")
    s.add_argument("--light-set", choices=LIGHT_SETS, help=f"default {SynthOptions.light_set}")
    s.add_argument("--test-lights", type=int, help=f"default {SynthOptions.test_lights}")
    s.add_argument("--bits", type=int, choices=(8, 16), help=f"default {SynthOptions.bits}")
    s.add_argument("--format", choices=("png", "jpg", "tif", "exr"),
                   help=f"default {SynthOptions.format}; {CaptureOptions.format} with --spheres")
    s.add_argument("--no-shadows", action="store_true")
    s.add_argument("--seed", type=int, help=f"default {SynthOptions.seed}")
    s.add_argument("--spheres", type=int, default=0, choices=(0, 1, 2),
                   help="photographs of a capture session instead: the coin beside 1 or 2 mirror spheres "
                        "and a white target, no light file (input for relume prepare)")
    s.add_argument("--shake", type=float, metavar="PX", help="with --spheres: camera shake (px)")
    s.add_argument("--intensity-jitter", type=float, metavar="F",
                   help="with --spheres: each lamp's relative brightness varies by F")
    s.add_argument("--no-white-target", action="store_true", help="with --spheres: no white target in the frame")
    s.add_argument("--sphere-style", choices=SPHERE_STYLES,
                   help="with --spheres: chrome balls that reflect a lit room (default), or black glass balls on "
                        "black velvet under a dark dome, the usual dome setup (a faint dark disc that casts a "
                        "shadow, one small saturated highlight)")
    s.add_argument("--sphere-radius", type=float, metavar="PX",
                   help="with --spheres: the spheres' radius in px (default 0.12 of --size, at most 0.14)")
    s.set_defaults(run=_synth)

    pr = sub.add_parser("prepare", help="photographs with a mirror sphere -> an aligned 16-bit stack and its .lp")
    pr.add_argument("photos", help="a folder of photographs (JPEG, PNG, TIFF, EXR, camera RAW)")
    pr.add_argument("--out", required=True, help="the stack folder to write")
    pr.add_argument("--sphere", nargs=3, type=float, action="append", metavar=("X", "Y", "R"),
                    help="a mirror sphere's circle in px (repeat for several; default: found)")
    pr.add_argument("--grey", nargs=4, type=int, metavar=("X", "Y", "W", "H"), help="a neutral patch: white balance")
    pr.add_argument("--white", nargs=4, type=int, metavar=("X", "Y", "W", "H"),
                    help="a matte white target: per-image light intensity")
    pr.add_argument("--normalise", choices=("auto", "white", "sphere", "none"),
                    help=f"intensity normalisation (default {PrepareOptions.normalise}: white when --white is given)")
    pr.add_argument("--crop", nargs=4, type=int, metavar=("X", "Y", "W", "H"), help="the part to keep")
    pr.add_argument("--mask", help="an image the photographs' size, non-zero on the object: written cropped as "
                                   "STACK/mask.png, for relume build --mask")
    pr.add_argument("--align", choices=("spheres", "ecc", "none"),
                    help="how to register the photographs: on the spheres' outlines (default), ECC on the "
                         "whole frame's gradients, or not at all (the camera did not move)")
    pr.add_argument("--focal-px", type=float,
                    help="focal length in px (0: orthographic view; default: from the metadata when it says)")
    pr.set_defaults(run=_prepare)

    d = sub.add_parser("demo", help="make the demo collection (synthetic coins), build its site and serve the kiosk")
    d.add_argument("--out", default="relume-demo", help="working folder (default: ./relume-demo)")
    d.add_argument("--port", type=int, default=8000)
    d.add_argument("--no-serve", action="store_true", help="build only")
    d.set_defaults(run=_demo)

    c = sub.add_parser("validate", help="check a collection XML: schema, references, media, hotspots, languages")
    c.add_argument("content")
    c.set_defaults(run=_validate)

    t = sub.add_parser("site", help="validate a collection, build its faces and write the static site")
    t.add_argument("content")
    t.add_argument("--out", required=True)
    t.set_defaults(run=_site)

    ed = sub.add_parser("edit", help="the curator's visual editor of a collection XML, on 127.0.0.1")
    ed.add_argument("content", help="the collection XML (opened even with problems, which the page shows)")
    ed.add_argument("--port", type=int, default=8000, metavar="N", help="default 8000; 0 picks a free port")
    ed.add_argument("--site", metavar="DIR", help="where its faces are built (default: a folder for this file "
                                                  "under $XDG_CACHE_HOME or ~/.cache, relume/edit/)")
    ed.set_defaults(run=_edit)

    v = sub.add_parser("serve", help="serve a face (in the viewer) or a site on 127.0.0.1")
    v.add_argument("path")
    v.add_argument("--port", type=int, default=8000, help="0 picks a free port")
    v.set_defaults(run=_serve)

    bench = sub.add_parser("bench", help="accuracy, speed and memory of the builder")
    bench.add_argument("--quick", action="store_true", help="a run of a few minutes")
    bench.add_argument("--data", default=None, help="shared data folder (default: ../shared/data)")
    bench.add_argument("--only", choices=_BenchSections(), action="append", metavar="SECTION",
                       help="run only this section (repeatable): %(choices)s")
    bench.add_argument("--plots", metavar="DIR", help="also draw error against build time and bytes (needs matplotlib)")
    bench.add_argument("--markdown", metavar="FILE", help="also write the tables, with the date and the command, "
                                                        "to FILE")
    bench.set_defaults(run=_bench)
    return p


def options_from(cls, args, **given):
    """An options dataclass from the command line: each field the user gave
    (same name, not None), the dataclass's default for the others, so that
    the defaults live in one place."""
    names = {f.name for f in dataclasses.fields(cls)}
    values = {k: v for k, v in vars(args).items() if k in names and v is not None}
    return cls(**{**values, **given})


def _build(args):
    from .formats.info import summary_line
    from .make.build import Options, build

    out = args.out or default_face(args.stack)
    options = options_from(Options, args)
    if options.tile_size < 16 or options.tile_size & (options.tile_size - 1):
        raise InputError(args.stack, f"--tile-size must be a power of two >= 16, not {options.tile_size}")
    info = build(args.stack, out, options)
    print(f"{out}: {summary_line(info)}")


def default_face(stack):
    """Where a face goes without --out: beside the stack's folder (or the
    fitted file), as NAME.face."""
    if os.path.isfile(stack) and not stack.lower().endswith(".lp"):
        return os.path.splitext(os.path.abspath(stack))[0] + ".face"
    folder = stack if os.path.isdir(stack) else os.path.dirname(os.path.abspath(stack))
    return os.path.abspath(folder).rstrip(os.sep) + ".face"


def _render(args):
    from .core.imageio import write_image
    from .formats import is_tiled

    light = np.array(args.light, np.float64)
    if not np.all(np.isfinite(light)) or np.linalg.norm(light) < 1e-9:
        raise InputError(args.output, f"--light must be a finite non-zero vector, not {' '.join(map(str, args.light))}")
    light = light / np.linalg.norm(light)
    params = _mode_params(args)
    if not is_tiled(args.face):
        rgba = _render_file(args, light)
    else:
        from .face.manifest import read_face
        from .face.render import render

        rgba = render(read_face(args.face), light, args.level, args.mode, params)
    write_image(args.output, rgba)
    print(f"{args.output}: {rgba.shape[1]}x{rgba.shape[0]}")


def _mode_params(args):
    try:
        return mode_params(MODES[args.mode], parse_params(args.param))
    except (KeyError, ValueError) as e:
        raise InputError(args.output, e.args[0]) from None


def _render_file(args, light):
    from .face.render import render_coefficients
    from .formats import open_coefficients

    if args.level is not None:
        raise InputError(args.face, "a .rti or .ptm file (or a folder of plane images) holds one level; "
                                    "build it into a face for --level")
    if args.mode != "relight":
        raise InputError(args.face, f"--mode {args.mode} needs the derived layers of a face: relume build "
                                    f"{args.face} --out FACE, then render FACE")
    return render_coefficients(open_coefficients(args.face), light)


def _export(args):
    from .formats.export import export

    print(f"{args.output}: {export(args.face, args.output, args.jpeg, args.quality)}")


def _info(args):
    from .formats.info import show

    show(args.face, args.json)


def _synth(args):
    from .core.progress import bar
    from .synth.stack import SynthOptions, synth

    if args.spheres:
        return _synth_capture(args)
    options = options_from(SynthOptions, args, shadows=not args.no_shadows)
    if options.format == "jpg" and options.bits != 8:
        raise InputError(args.out, "JPEG holds 8 bits only; use --format png or tif for 16 bits")
    if options.size < 16 or options.lights < 1:
        raise InputError(args.out, "--size must be at least 16 and --lights at least 1")
    synth(args.out, options, progress=lambda items, total: bar(items, total, "render"))
    print(f"{args.out}: {options.lights} images of {options.size}x{options.size} ({options.light_set}), "
          f"{options.test_lights} held-out in Test/, ground truth in truth/")


def _synth_capture(args):
    from .core.progress import bar
    from .synth.capture import CaptureOptions, largest_radius, synth_capture

    options = options_from(CaptureOptions, args, white_target=not args.no_white_target)
    if options.format == "jpg" and options.bits != 8:
        raise InputError(args.out, "JPEG holds 8 bits only; use --format png or tif for 16 bits")
    if options.size < 64 or options.lights < 1:
        raise InputError(args.out, "--size must be at least 64 and --lights at least 1 with --spheres")
    if options.sphere_radius is not None and not 4 <= options.sphere_radius <= largest_radius(options.size):
        raise InputError(args.out, f"--sphere-radius must be between 4 and {largest_radius(options.size):g} px "
                                   f"with --size {options.size}")
    synth_capture(args.out, options, progress=lambda items, total: bar(items, total, "render"))
    target = " and a white target" if options.white_target else ""
    print(f"{args.out}: {options.lights} photographs with {options.spheres} {options.sphere_style} mirror "
          f"sphere(s){target}; true lights, shakes and intensities in truth/")


def _prepare(args):
    from .capture.prepare import PrepareOptions, prepare, table

    options = options_from(PrepareOptions, args, spheres=tuple(tuple(s) for s in args.sphere or ()))
    records, summary = prepare(args.photos, args.out, options)
    for line in table(records):
        print(line)
    print(f"{args.out}: {summary}")
    if args.mask:
        print(f"build it with: relume build {args.out} --mask {os.path.join(args.out, 'mask.png')}")


def _demo(args):
    from .core.progress import bar
    from .site.demo import make_demo

    print(f"making the demo collection in {args.out} (synthetic coins: demo content) ...")
    site, summary = make_demo(args.out, progress=lambda items, total: bar(items, total, "render"))
    print(f"{site}: {summary}")
    if not args.no_serve:
        _serve(argparse.Namespace(path=site, port=args.port))


def _validate(args):
    from .site.content import read_collection

    collection = read_collection(args.content)
    for line in collection.warning_lines():
        print(line, file=sys.stderr)
    print(f"{args.content}: valid ({len(collection.faces)} faces, {len(collection.media)} media files)")


def _site(args):
    from .site.site import build_site

    summary = build_site(args.content, args.out)
    print(f"{args.out}: {summary}")


def _serve(args):
    from .site.serve import end_stopped, serve

    def ready(url):
        print(f"serving {os.path.abspath(args.path)} at {url} (Ctrl-C to stop)", flush=True)

    serve(args.path, args.port, ready)
    end_stopped()


def _edit(args):
    from .site.editorserver import edit
    from .site.serve import end_stopped

    def ready(site, url):
        print(f"editing {os.path.abspath(args.content)}; its faces are built in {site} (Ctrl-C to stop)")
        print(url, flush=True)

    edit(args.content, args.port, args.site, ready)
    end_stopped()



class _BenchSections:
    """``relume bench --only``'s choices: the names in the bench registry, imported only when argparse checks or
    lists them (the package is heavy, and no other command needs it; hence the metavar, which spares argparse
    listing them as it adds the option)."""

    def __contains__(self, name):
        return name in self._names()

    def __iter__(self):
        return iter(self._names())

    @staticmethod
    def _names():
        from .bench import NAMES

        return NAMES


def _bench(args):
    from .bench import run

    report = run(quick=args.quick, data=args.data, only=args.only, plots=args.plots)
    if args.markdown:
        command = "relume bench " + " ".join(sys.argv[2:]) if sys.argv[1:2] == ["bench"] else "relume bench"
        with open(args.markdown, "w", encoding="utf-8") as f:
            f.write(f"# Benchmark run\n\n`{command}`\n\n{report}\n")
        print(f"\n{args.markdown}: written")


if __name__ == "__main__":
    sys.exit(main())
