"""``relume info``: what a face (or a file fitted elsewhere) holds: size,
basis, levels, tiles, bytes, and the error its quantisation implies."""

import json
import math

from ..core.camera_raw import Development, is_raw, raw_info
from ..face.deepzoom import disk_bytes
from ..face.manifest import read_face
from . import is_tiled, open_coefficients


def show(path, as_json=False):
    """Print what the face folder, fitted file or camera RAW photograph at ``path`` holds (as JSON when asked)."""
    if is_raw(path):
        return _raw_info(path, as_json)
    if not is_tiled(path):
        return _file_info(path, as_json)
    face = read_face(path)
    if as_json:
        print(json.dumps(face_summary(face), indent=1))
    else:
        print_info(face)


def _file_info(path, as_json):
    c = open_coefficients(path)
    summary = {"path": c.path, "format": c.kind, "width": c.width, "height": c.height, "basis": c.basis.name,
               "bytes": disk_bytes(c.path)}
    if as_json:
        print(json.dumps(summary, indent=1))
        return
    print(f"file      {c.path} ({c.kind})")
    print(f"size      {c.width} x {c.height} px")
    print(f"basis     {c.basis.name} ({c.basis.family}, {c.basis.colorspace}, {c.basis.terms} terms)")
    print(f"bytes     {summary['bytes']:,} ({8 * summary['bytes'] / (c.width * c.height):.2f} bits per pixel)")


# LibRaw's orientation codes (of EXIF's 1-8): how the developed photograph is turned from the sensor's
TURNS = {0: "as the sensor holds it", 1: "mirrored left to right", 2: "mirrored top to bottom",
         3: "turned 180 degrees", 4: "turned 90 degrees anticlockwise and mirrored",
         5: "turned 90 degrees anticlockwise", 6: "turned 90 degrees clockwise",
         7: "turned 90 degrees clockwise and mirrored"}


def _raw_info(path, as_json):
    info = raw_info(path)
    m = info.metadata
    summary = {"path": path, "format": "camera RAW", "width": info.width, "height": info.height,
               "camera": " ".join(filter(None, (m.get("Make"), m.get("Model")))) or None,
               "sensor": m["raw:colours"], "black": m["raw:black"], "white": m["raw:white"],
               "as_shot_white_balance": m["raw:as_shot"], "orientation": m["raw:orientation"],
               "focal_length_mm": m.get("Exif:FocalLength"), "developed": Development().describe()}
    if as_json:
        print(json.dumps(summary, indent=1))
        return
    d = summary["developed"]
    print(f"file      {path} (camera RAW{', ' + summary['camera'] if summary['camera'] else ''})")
    print(f"size      {info.width} x {info.height} px as developed ({TURNS[summary['orientation']]})")
    print(f"sensor    {summary['sensor']}, black {'/'.join(map(str, summary['black']))}, white {summary['white']}, "
          f"white balance as shot {' '.join(f'{v:g}' for v in summary['as_shot_white_balance'])}")
    focal = summary["focal_length_mm"]
    print(f"lens      {f'{focal:g} mm' if focal else 'focal length not recorded'}")
    print(f"develops  linear, demosaic {d['demosaic']}, white balance {d['white_balance']}, {d['colour']}, "
          "16-bit sRGB-encoded for the fit")


def print_info(face):
    """What a face holds, one line per topic."""
    summary = face_summary(face)
    print(f"face      {face.path}")
    mm = summary["pixel_size_mm"]
    print(f"size      {face.width} x {face.height} px" + (f", {mm:g} mm a pixel: {face.width * mm:.1f} x "
                                                         f"{face.height * mm:.1f} mm" if mm else ""))
    stored = face.info.get("colorspace", face.basis.colorspace)
    colorspace = face.basis.colorspace + ("" if stored == face.basis.colorspace else f" from the file's {stored}")
    print(f"basis     {face.basis.name} ({face.basis.family}, {colorspace}, {face.basis.terms} terms), "
          f"theta clamp {math.degrees(face.theta_max):.2f} deg")
    print(f"levels    {summary['levels']} ({', '.join(f'{w}x{h}' for w, h in summary['level_sizes'][-3:])} ...)")
    encoding = "".join(f", {word} {summary[k]}" for k, word in (("tile_quality", "quality"), ("tile_chroma", "chroma"))
                       if summary.get(k))
    print(f"tiles     {summary['tiles']} of {summary['tile_slots']} stored ({summary['layout']}, {face.tile_size} px, "
          f"overlap {face.overlap}, {face.format}{encoding})")
    print(f"layers    {', '.join(_layer_words(k, v, summary['layer_tiles'].get(k)) for k, v in face.layers.items())}")
    print(f"bytes     {summary['bytes']:,} ({summary['bits_per_pixel']:.2f} bits per full-resolution pixel; "
          + ", ".join(f"{k} {v:,}" for k, v in summary["layer_bytes"].items()) + ")")
    choice = face.info.get("relume", {}).get("basis_choice", {})
    tried = ", ".join(f"{k} {v} dB" for k, v in choice.get("loo_psnr", {}).items())
    if "target_psnr" in choice:
        print(f"auto      target {choice['target_psnr']} dB at leave-one-out lights "
              f"({'met' if choice['met'] else 'not met'}): {tried}")
    elif "slack_db" in choice:
        print(f"auto      {choice['chosen']}: the smallest within {choice['slack_db']} dB of the best at leave-one-out "
              f"lights, or rbf where all are under {choice['rbf_below_db']} dB: {tried}")
    raw = face.info.get("relume", {}).get("stack", {}).get("camera_raw")
    if raw:
        print(f"source    camera RAW: demosaic {raw['demosaic']}, white balance {raw['white_balance']}, "
              f"{raw['colour']}")
    q = summary.get("relit_psnr_estimate")
    print(f"error     {'8-bit quantisation ~%.1f dB PSNR at the captured lights' % q if q else 'not recorded'}")
    for w in summary.get("warnings", []):
        print(f"warning   {w}")


def face_summary(face):
    """What ``relume info`` reports, as a dict."""
    tiles = sum(int(l.present.sum()) for l in face.levels)
    slots = sum(l.present.size for l in face.levels)
    total = disk_bytes(face.path)
    r = face.info.get("relume", {})
    return {
        "path": face.path, "width": face.width, "height": face.height, "basis": face.basis.name,
        "theta_max": face.theta_max, "levels": len(face.levels),
        "level_sizes": [(l.width, l.height) for l in face.levels], "tiles": tiles, "tile_slots": slots,
        "layout": face.tiles.layout,
        "layers": {k: v.images for k, v in face.layers.items()}, "bytes": total,
        "layer_bytes": {k: _layer_bytes(face, v) for k, v in face.layers.items()},
        "tile_quality": r.get("tile_quality"), "tile_chroma": r.get("tile_chroma"),
        "layer_tiles": {k: v["tiles"] for k, v in r.get("layers", {}).items() if v.get("tiles")},
        "bits_per_pixel": 8 * total / (face.width * face.height),
        "relit_psnr_estimate": r.get("quantisation", {}).get("relit_psnr_estimate"),
        "pixel_size_mm": face.info.get("pixelSizeInMM"),
        "warnings": r.get("fit", {}).get("warnings", []),
    }


def _layer_words(name, layer, tiles):
    """'normals (1 images, quality 90, chroma 4:4:4)': a layer, and its tiles' JPEG settings where recorded."""
    words = f"{len(layer.images)} images" + (f", quality {tiles['quality']}, chroma {tiles['chroma']}" if tiles else "")
    return f"{name} ({words})"


def _layer_bytes(face, layer):
    """Bytes on disk of a layer's pyramids (tiles and descriptors): what a viewer showing it may fetch."""
    return sum(face.tiles.image_bytes(image) for image in layer.images)


def summary_line(info):
    """One line on a face just built: size, basis, levels, mask, the 8-bit step's error."""
    r = info["relume"]
    return (f"{info['width']}x{info['height']} {r['basis']}, {len(r['levels'])} levels, "
            f"mask {100 * r['mask']['coverage']:.0f}%, 8-bit step ~{r['quantisation']['relit_psnr_estimate']} dB")
