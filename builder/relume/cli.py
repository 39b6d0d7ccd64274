"""The ``relume`` command line.

Exit status: 0 on success; 2 on bad input or usage, with one line on stderr
naming the file and what is wrong; 1 only for a bug.
"""

import argparse
import os
import re
import signal
import sys
import threading

# Relume spreads its work over processes (--jobs, the band reader's decoders) and fits with BLAS one
# thread a process (make.build): the threads OpenBLAS starts when numpy is imported would only cost
# each command about 0.3 s of CPU and compete with those processes. Set before that import; a
# user's own setting stands.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from . import commands  # noqa: E402 (after the setting above)
from .core.errors import ContentErrors, ReportedError
from .core.progress import quiet_libraries
from .face.modes import MODES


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


def _positive(text):
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"a whole number of at least 1, not {text!r}")
    return value


def _put_back(args):
    """A face or site that a killed swap left hidden is put back before the command reads it."""
    from .core.atomic import recover

    for name in ("face", "path", "stack"):
        if isinstance(getattr(args, name, None), str):
            recover(getattr(args, name))


def _parser():
    from .capture.prepare import PrepareOptions
    from .core.camera_raw import DEFAULT_DEMOSAIC, DEMOSAICS
    from .core.bases import BASES, BASIS_NAMES, TABLE_FAMILIES
    from .core.encoding import ENCODINGS
    from .core.lights import LIGHT_SETS
    from .face.deepzoom import FORMATS
    from .fit.analyse import MAPS as ANALYSIS_MAPS, OD_THRESHOLD, OUTLIER_MAPS
    from .fit.stack import NON_FINITE
    from .formats.ptmfile import JPEG_QUALITY
    from .make.build import Options
    from .make.quality import CHROMA, TABLE_QUALITY, TILE_QUALITY
    from .synth.capture import SPHERE_STYLES, CaptureOptions
    from .synth.design import DESIGNS, METALS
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
                        "halved or full per face for RGB bases, whichever the predicted error allows; full for lptm, "
                        "rbf and bln, and where a quality is given; relume bench --only storage measures both)")
    b.add_argument("--encoding", choices=ENCODINGS,
                   help=f"how the images encode light, for the normals (default {Options.encoding}: "
                        "from their metadata)")
    b.add_argument("--demosaic", choices=DEMOSAICS,
                   help=f"camera RAW: LibRaw's demosaic for Bayer sensors (default {DEFAULT_DEMOSAIC}; relume bench "
                        "--only raw measures each)")
    b.add_argument("--non-finite", choices=NON_FINITE,
                   help=f"NaN or infinite pixels of float images: stop with an error (default {Options.non_finite}), "
                        "or set them to 0 and say so")
    b.add_argument("--layers", metavar="NAME,...", help="analysis maps stored as layers of the face too: "
                   + ", ".join(OUTLIER_MAPS) + " (see relume analyse)")
    b.add_argument("--pixel-size", type=float, metavar="MM", help="the size of a pixel on the object in mm, for "
                   "measuring (written as pixelSizeInMM, as Relight and OpenLIME do; a re-tiled face keeps its own)")
    b.add_argument("--band", action="append", default=[], metavar="NAME=STACK",
                   help="a spectral band (ir=IR.lp), repeatable: a stack of the same size with its own lights, "
                        "stored as a relightable layer band:NAME, a plane per term")
    b.set_defaults(run=commands.build)

    a = sub.add_parser("analyse", help="a stack's analysis maps (outliers, statistics, terms, normals) as images")
    a.add_argument("stack", help=".lp light file or a folder holding exactly one")
    a.add_argument("--out", required=True, help="the folder to write (replaced whole)")
    a.add_argument("--maps", default=",".join(ANALYSIS_MAPS), metavar="NAME,...",
                   help="comma-separated: " + ", ".join(ANALYSIS_MAPS) + ", percentile:P, coefficient:K (default: "
                        "all but those two)")
    a.add_argument("--threshold", type=float, default=OD_THRESHOLD, metavar="T",
                   help=f"od: a light is an outlier past T times the pixel's albedo (default {OD_THRESHOLD:g})")
    a.add_argument("--basis", default="hsh3", choices=(*BASES, *TABLE_FAMILIES),
                   help="the basis of lo-fit (a polynomial) and coefficient:K (rbf, bln: principal components)")
    a.add_argument("--encoding", choices=ENCODINGS, help="how the images encode light (default: from their metadata)")
    a.set_defaults(run=commands.analyse)

    pf = sub.add_parser("profile", help="a point's appearance profile over the light hemisphere, plotted (and as CSV)")
    pf.add_argument("source", help="a stack (.lp or its folder): its samples interpolated; or a face folder: its rule")
    pf.add_argument("--at", nargs=2, type=float, required=True, metavar=("X", "Y"), help="full-resolution pixel")
    pf.add_argument("--radius", type=float, default=0.0, metavar="R", help="the mean of a disc of R px (default 0)")
    pf.add_argument("--vs", nargs=2, type=float, metavar=("X2", "Y2"), help="a second point: both, and their difference")
    pf.add_argument("-o", "--output", required=True, help="the plot, a PNG")
    pf.add_argument("--csv", metavar="FILE", help="also the samples: lx, ly, then a value per channel (and point)")
    pf.set_defaults(run=commands.profile)

    r = sub.add_parser("render", help="relight a face from its tiles (or a .rti or .ptm file)")
    r.add_argument("face", help="a face folder, or a .rti or .ptm file")
    r.add_argument("--light", nargs=3, type=float, metavar=("LX", "LY", "LZ"), default=(0.0, 0.0, 1.0))
    r.add_argument("-o", "--output", required=True, help="PNG to write")
    r.add_argument("--level", type=int, help="Deep Zoom level (default: full resolution)")
    r.add_argument("--layer", metavar="NAME", help="draw a layer as it is stored (an analysis map grey, from its "
                                                   "range; normals as a normal map; a band's with --band) instead of relighting; with --mode map, "
                                                   "an analysis map in false colour (--param low=0 high=1: the scale's "
                                                   "ends as fractions of its range)")
    r.add_argument("--band", metavar="NAME", help="relight a spectral band of the face (relume build --band)")
    r.add_argument("--composite", metavar="R,G,B", help="a false-colour composite: three of the face's bands, visible "
                                                        "(its luminance), red, green, blue, one a channel (e.g. ir,red,green)")
    r.add_argument("--mode", default="relight", choices=MODES)
    r.add_argument("--param", action="append", default=[], metavar="KEY=VALUE", help="a parameter of --mode, "
                   "repeatable (specular: " + ", ".join(f"{k}={v:g}" for k, v in MODES["specular"].params.items()) + ")")
    r.set_defaults(run=commands.render)

    e = sub.add_parser("export", help="write a face (or a fitted file) as .rti or .ptm, for RTIViewer")
    e.add_argument("face", help="a face folder, or a .rti or .ptm file")
    e.add_argument("-o", "--output", required=True, help="FILE.rti (HSH faces) or FILE.ptm (ptm, lptm faces)")
    e.add_argument("--jpeg", action="store_true", help="JPEG-compressed .ptm planes (PTM_FORMAT_JPEG_RGB/LRGB)")
    e.add_argument("--quality", type=int, default=JPEG_QUALITY,
                   help=f"JPEG quality with --jpeg (default {JPEG_QUALITY})")
    e.set_defaults(run=commands.export)

    i = sub.add_parser("info", help="what a face (or a .rti or .ptm file, or a camera RAW photograph) holds")
    i.add_argument("face")
    i.add_argument("--json", action="store_true", help="print the summary as JSON")
    i.set_defaults(run=commands.info)

    s = sub.add_parser("synth", help="write a synthetic coin stack with ground truth")
    s.add_argument("out")
    s.add_argument("--size", type=int, help=f"px (default {SynthOptions.size}; {CaptureOptions.size} with --spheres)")
    s.add_argument("--lights", type=int, help=f"default {SynthOptions.lights}; {CaptureOptions.lights} with --spheres")
    s.add_argument("--light-set", choices=LIGHT_SETS, help=f"default {SynthOptions.light_set}")
    s.add_argument("--test-lights", type=int, help=f"default {SynthOptions.test_lights}")
    s.add_argument("--bits", type=int, choices=(8, 16), help=f"default {SynthOptions.bits}")
    s.add_argument("--format", choices=("png", "jpg", "tif", "exr", "dng"),
                   help=f"default {SynthOptions.format}; {CaptureOptions.format} with --spheres; dng: camera RAW, "
                        "12-bit RGGB mosaics (held-out images and bands as 16-bit PNG)")
    s.add_argument("--no-shadows", action="store_true")
    s.add_argument("--bands", metavar="NAME,...", help="also grey stacks of spectral bands (e.g. ir,uv), each with "
                                                    "its own free-hand lights in OUT/NAME; the first shows a hidden "
                                                    "pattern (truth/pattern.png) that the others do not")
    s.add_argument("--seed", type=int, help=f"default {SynthOptions.seed}")
    s.add_argument("--design", choices=DESIGNS,
                   help=f"the relief: a laureate head or a wreath around S C (default {SynthOptions.design})")
    s.add_argument("--metal", choices=METALS,
                   help=f"what the coin is struck in, and so its patina: green on bronze, tarnish on silver, dirt on "
                        f"electrum (default {SynthOptions.metal})")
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
    s.set_defaults(run=commands.synth)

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
    pr.add_argument("--demosaic", choices=DEMOSAICS,
                    help=f"camera RAW: LibRaw's demosaic for Bayer sensors (default {DEFAULT_DEMOSAIC}; relume bench "
                         "--only raw measures each)")
    pr.set_defaults(run=commands.prepare)

    d = sub.add_parser("demo", help="make the demo collection (synthetic coins), build its site and serve the kiosk")
    d.add_argument("--out", default="relume-demo", help="working folder (default: ./relume-demo)")
    d.add_argument("--port", type=int, default=8000)
    d.add_argument("--no-serve", action="store_true", help="build only")
    d.set_defaults(run=commands.demo)

    c = sub.add_parser("validate", help="check a collection XML: schema, references, media, hotspots, languages")
    c.add_argument("content")
    c.set_defaults(run=commands.validate)

    t = sub.add_parser("site", help="validate a collection, build its faces and write the static site")
    t.add_argument("content")
    t.add_argument("--out", required=True)
    t.add_argument("--jobs", type=_positive, metavar="N", help="faces built at once (default: one per core)")
    t.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="build the faces on a Dask cluster's workers (they must see the same paths)")
    t.set_defaults(run=commands.site)

    ed = sub.add_parser("edit", help="the curator's visual editor of a collection XML, on 127.0.0.1")
    ed.add_argument("content", help="the collection XML (opened even with problems, which the page shows)")
    ed.add_argument("--port", type=int, default=8000, metavar="N", help="default 8000; 0 picks a free port")
    ed.add_argument("--site", metavar="DIR", help="where its faces are built (default: a folder for this file "
                                                  "under $XDG_CACHE_HOME or ~/.cache, relume/edit/)")
    ed.set_defaults(run=commands.edit)

    v = sub.add_parser("serve", help="serve a face (in the viewer) or a site on 127.0.0.1")
    v.add_argument("path")
    v.add_argument("--port", type=int, default=8000, help="0 picks a free port")
    v.set_defaults(run=commands.serve)

    k = sub.add_parser("kiosk", help="the site on a touch kiosk: Chromium full screen on it, started again if it ends")
    k.add_argument("path", metavar="SITE", help="a site that relume site built")
    k.add_argument("--port", type=int, default=8000, metavar="N", help="default 8000; 0 picks a free port")
    k.add_argument("--browser", metavar="PATH", help="Chromium (default: /usr/bin/chromium, or chromium, "
                                                     "chromium-browser, google-chrome on PATH)")
    k.add_argument("--profile", metavar="DIR", help="the browser's own profile (default: relume-kiosk under "
                                                    "$XDG_STATE_HOME or ~/.local/state)")
    k.set_defaults(run=commands.kiosk)

    bench = sub.add_parser("bench", help="accuracy, speed and memory of the builder")
    bench.add_argument("--quick", action="store_true", help="a run of a few minutes")
    bench.add_argument("--data", default=None, help="shared data folder (default: ../shared/data)")
    bench.add_argument("--only", choices=_BenchSections(), action="append", metavar="SECTION",
                       help="run only this section (repeatable): %(choices)s")
    bench.add_argument("--plots", metavar="DIR", help="also draw error against build time and bytes")
    bench.add_argument("--markdown", metavar="FILE", help="also write the tables, with the date and the command, "
                                                        "to FILE")
    bench.set_defaults(run=commands.bench)
    return p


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


if __name__ == "__main__":
    sys.exit(main())
