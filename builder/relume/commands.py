"""What each ``relume`` command does, given its parsed arguments (``cli`` parses them)."""

import argparse
import dataclasses
import os
import re
import sys

import numpy as np

from .core.errors import InputError
from .face.modes import MODES, mode_params, parse_params


def options_from(cls, args, **given):
    """An options dataclass from the command line: each field the user gave
    (same name, not None), the dataclass's default for the others, so that
    the defaults live in one place."""
    names = {f.name for f in dataclasses.fields(cls)}
    values = {k: v for k, v in vars(args).items() if k in names and v is not None}
    return cls(**{**values, **given})


def build(args):
    from .formats.info import summary_line
    from .make.build import Options, build

    out = args.out or default_face(args.stack)
    layers = tuple(n.strip() for n in (args.layers or "").split(",") if n.strip())
    if any("=" not in given for given in args.band):
        raise InputError(args.stack, f"--band takes NAME=STACK, not {next(g for g in args.band if '=' not in g)!r}")
    bands = tuple(tuple(given.split("=", 1)) for given in args.band)
    options = options_from(Options, args, layers=layers, bands=bands, development=development(args))
    if options.tile_size < 16 or options.tile_size & (options.tile_size - 1):
        raise InputError(args.stack, f"--tile-size must be a power of two >= 16, not {options.tile_size}")
    info = build(args.stack, out, options)
    print(f"{out}: {summary_line(info)}")


def development(args):
    """How camera RAW photographs are developed, from --demosaic."""
    from .core.camera_raw import Development

    return Development(demosaic=args.demosaic) if args.demosaic else Development()


def default_face(stack):
    """Where a face goes without --out: beside the stack's folder (or the
    fitted file), as NAME.face."""
    if os.path.isfile(stack) and not stack.lower().endswith(".lp"):
        return os.path.splitext(os.path.abspath(stack))[0] + ".face"
    folder = stack if os.path.isdir(stack) else os.path.dirname(os.path.abspath(stack))
    return os.path.abspath(folder).rstrip(os.sep) + ".face"


def analyse(args):
    from .fit.analyse import analyse, parse_maps, write_maps
    from .fit.stack import developed, open_stack

    try:
        maps = parse_maps(args.maps, args.basis)
    except ValueError as e:
        raise InputError(args.out, f"--maps: {e}") from None
    if not 0 < args.threshold < 10:
        raise InputError(args.out, f"--threshold must be above 0 and below 10, not {args.threshold:g}")
    with developed(open_stack(args.stack, args.encoding or "auto")) as stack:
        try:
            found = analyse(stack, maps, args.threshold, args.basis)
        except ValueError as e:
            raise InputError(args.out, f"--maps: {e}") from None
    names = write_maps(args.out, found, maps)
    print(f"{args.out}: {', '.join(names)} ({stack.width}x{stack.height}, {stack.count} lights)")


def profile(args):
    from .face.profile import plot, profiles_of, write_csv

    if not 0 <= args.radius <= 1000:
        raise InputError(args.output, f"--radius must be from 0 to 1000 px, not {args.radius:g}")
    if not args.output.lower().endswith(".png"):
        raise InputError(args.output, "-o must name a .png file")
    points = [tuple(args.at)] + ([tuple(args.vs)] if args.vs else [])
    profiles, captured = profiles_of(args.source, points, args.radius)
    disc = f" (r {args.radius:g})" if args.radius else ""
    plot(args.output, profiles, [f"{x:g}, {y:g}{disc}" for x, y in points], captured)
    if args.csv:
        write_csv(args.csv, profiles)
    peaks = ", ".join(f"peak/mean {np.nanmax(p) / max(np.nanmean(p), 1e-12):.2f}" for p in profiles)
    print(f"{args.output}: {len(points)} profile(s) of {args.source}, {peaks}")


def render(args):
    from .core.imageio import write_image

    light = np.array(args.light, np.float64)
    if not np.all(np.isfinite(light)) or np.linalg.norm(light) < 1e-9:
        raise InputError(args.output, f"--light must be a finite non-zero vector, not {' '.join(map(str, args.light))}")
    rgba = _rendered(args, light / np.linalg.norm(light), _mode_params(args))
    write_image(args.output, rgba)
    print(f"{args.output}: {rgba.shape[1]}x{rgba.shape[0]}")


def _rendered(args, light, params):
    """(H, W, 4) uint8 of what ``relume render``'s arguments ask for."""
    from .formats import is_tiled

    if args.composite:
        return _render_composite(args, light)
    if args.mode == "map" and not (args.layer and is_tiled(args.face)):
        raise InputError(args.face, "--mode map draws an analysis map of a face folder in false colour: "
                                    "--layer NAME (relume build --layers lo,od)")
    if args.layer and (args.mode not in ("relight", "map") or not is_tiled(args.face)):
        raise InputError(args.face, "--layer draws a face's stored layer (a face folder, no --mode; a band's with "
                                    "--band), or its map in false colour with --mode map")
    if args.mode == "map":
        from .face.manifest import band_view, map_view, read_face
        from .face.render import render

        face = read_face(args.face)
        return render(map_view(band_view(face, args.band) if args.band else face, args.layer), light, args.level,
                      args.mode, params)
    if args.layer:
        from .face.manifest import band_layer, read_face
        from .face.render import render_layer

        name = band_layer(args.band, args.layer) if args.band else args.layer
        return render_layer(read_face(args.face), name, args.level)
    if args.band:
        from .face.manifest import band_view, read_face
        from .face.render import render

        return render(band_view(read_face(args.face), args.band), light, args.level, args.mode, params)
    if not is_tiled(args.face):
        return _render_file(args, light)
    from .face.manifest import read_face
    from .face.render import render

    return render(read_face(args.face), light, args.level, args.mode, params)


def _render_composite(args, light):
    from .face.composite import parse_composite, render_composite
    from .face.manifest import read_face
    from .formats import is_tiled

    if args.mode != "relight" or args.band or args.layer or args.param or not is_tiled(args.face):
        raise InputError(args.face, "--composite draws three relit images of a face folder: no --mode, --band, "
                                    "--layer or --param")
    face = read_face(args.face)
    return render_composite(face, parse_composite(face, args.composite), light, args.level)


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


def export(args):
    from .formats.export import export

    print(f"{args.output}: {export(args.face, args.output, args.jpeg, args.quality)}")


def info(args):
    from .formats.info import show

    show(args.face, args.json)


def synth(args):
    from .core.progress import bar
    from .synth.stack import SynthOptions, synth

    if args.spheres:
        return synth_capture(args)
    bands = tuple(b.strip() for b in (args.bands or "").split(",") if b.strip())
    if any(not re.fullmatch(r"[a-z][a-z0-9]{0,15}", b) for b in bands) or len(set(bands)) < len(bands):
        raise InputError(args.out, f"--bands: distinct names of lower-case letters and digits, not {args.bands!r}")
    options = options_from(SynthOptions, args, shadows=not args.no_shadows, bands=bands)
    if options.format == "jpg" and options.bits != 8:
        raise InputError(args.out, "JPEG holds 8 bits only; use --format png or tif for 16 bits")
    if options.size < 16 or options.lights < 1:
        raise InputError(args.out, "--size must be at least 16 and --lights at least 1")
    synth(args.out, options, progress=lambda items, total: bar(items, total, "render"))
    bands = f"; bands {', '.join(options.bands)} in {', '.join(b + '/' for b in options.bands)}" if options.bands else ""
    print(f"{args.out}: {options.lights} images of {options.size}x{options.size} ({options.light_set}), "
          f"{options.test_lights} held-out in Test/, ground truth in truth/{bands}")


def synth_capture(args):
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


def prepare(args):
    from .capture.prepare import PrepareOptions, prepare, table

    options = options_from(PrepareOptions, args, spheres=tuple(tuple(s) for s in args.sphere or ()))
    records, summary = prepare(args.photos, args.out, options)
    for line in table(records):
        print(line)
    print(f"{args.out}: {summary}")
    if args.mask:
        print(f"build it with: relume build {args.out} --mask {os.path.join(args.out, 'mask.png')}")


def demo(args):
    from .core.progress import bar
    from .site.demo import make_demo

    print(f"making the demo collection in {args.out} (synthetic coins: demo content) ...")
    site, summary = make_demo(args.out, progress=lambda items, total: bar(items, total, "render"))
    print(f"{site}: {summary}")
    if not args.no_serve:
        serve(argparse.Namespace(path=site, port=args.port))


def validate(args):
    from .site.content import read_collection

    collection = read_collection(args.content)
    for line in collection.warning_lines():
        print(line, file=sys.stderr)
    print(f"{args.content}: valid ({len(collection.faces)} faces, {len(collection.media)} media files)")


def site(args):
    from .site.site import build_site

    summary = build_site(args.content, args.out, jobs=args.jobs, scheduler=args.scheduler)
    print(f"{args.out}: {summary}")


def serve(args):
    from .site.serve import end_stopped, serve

    def ready(url):
        print(f"serving {os.path.abspath(args.path)} at {url} (Ctrl-C to stop)", flush=True)

    serve(args.path, args.port, ready)
    end_stopped()


def kiosk(args):
    from .site.kiosk import kiosk

    kiosk(args)


def edit(args):
    from .site.editorserver import edit
    from .site.serve import end_stopped

    def ready(site, url):
        print(f"editing {os.path.abspath(args.content)}; its faces are built in {site} (Ctrl-C to stop)")
        print(url, flush=True)

    edit(args.content, args.port, args.site, ready)
    end_stopped()



def bench(args):
    from .bench import run

    report = run(quick=args.quick, data=args.data, only=args.only, plots=args.plots)
    if args.markdown:
        command = "relume bench " + " ".join(sys.argv[2:]) if sys.argv[1:2] == ["bench"] else "relume bench"
        with open(args.markdown, "w", encoding="utf-8") as f:
            f.write(f"# Benchmark run\n\n`{command}`\n\n{report}\n")
        print(f"\n{args.markdown}: written")
