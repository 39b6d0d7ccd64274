"""JPEG encoders against the build's own, on a face's tiles: time, bytes and the decoded pixels.

    .venv/bin/pip install simplejpeg      (libjpeg-turbo 3 from its wheel; not a dependency of Relume)
    .venv/bin/python tools/bench-encoders.py FACE [QUALITY]

Decodes the face's JPEG tiles (up to 400 of at least 128 px) and codes them again with OpenCV (with
the Huffman tables fitted to each image, as the build does, and with the standard ones), OpenImageIO
and simplejpeg, all 4:4:4 at QUALITY (98 by default), passes interleaved, median of 5. Prints Markdown.
"""

import glob
import os
import statistics
import sys
import tempfile
import time

import cv2
import numpy as np
import OpenImageIO as oiio


def opencv(fitted_tables, quality):
    parameters = [cv2.IMWRITE_JPEG_QUALITY, quality, cv2.IMWRITE_JPEG_SAMPLING_FACTOR,
                  cv2.IMWRITE_JPEG_SAMPLING_FACTOR_444, cv2.IMWRITE_JPEG_OPTIMIZE, int(fitted_tables)]
    return lambda tile: cv2.imencode(".jpg", np.ascontiguousarray(tile[..., ::-1]), parameters)[1].tobytes()


def openimageio(quality, folder):
    path = os.path.join(folder, "tile.jpg")  # its Python binding writes files only

    def encode(tile):
        spec = oiio.ImageSpec(tile.shape[1], tile.shape[0], 3, oiio.UINT8)
        spec.attribute("Compression", f"jpeg:{quality}")
        spec.attribute("jpeg:subsampling", "4:4:4")
        out = oiio.ImageOutput.create(path)
        out.open(path, spec)
        out.write_image(tile)
        out.close()
        with open(path, "rb") as f:
            return f.read()
    return encode


def simple(quality):
    import simplejpeg
    return lambda tile: simplejpeg.encode_jpeg(tile, quality=quality, colorspace="RGB", colorsubsampling="444")


def psnr(tiles, coded):
    back = (cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)[..., ::-1] for data in coded)
    mse = np.mean([np.mean((a.astype(np.float64) - b) ** 2) for a, b in zip(tiles, back)])
    return 10 * np.log10(255**2 / mse)


def main(face, quality=98, runs=5):
    paths = sorted(glob.glob(os.path.join(face, "**", "*.jpg"), recursive=True))
    tiles = [t for t in (cv2.imread(p)[..., ::-1].copy() for p in paths) if min(t.shape[:2]) >= 128][:400]
    megapixels = sum(t.shape[0] * t.shape[1] for t in tiles) / 1e6
    with tempfile.TemporaryDirectory() as folder:
        coders = {"OpenCV, fitted Huffman tables (the build's)": opencv(True, quality),
                  "OpenCV, standard tables": opencv(False, quality), "OpenImageIO": openimageio(quality, folder)}
        try:
            coders["simplejpeg (libjpeg-turbo 3)"] = simple(quality)
        except ImportError:
            print("(simplejpeg is not installed: .venv/bin/pip install simplejpeg)\n")
        seconds, coded = {name: [] for name in coders}, {}
        for _ in range(runs):
            for name, encode in coders.items():
                start = time.perf_counter()
                coded[name] = [encode(tile) for tile in tiles]
                seconds[name].append(time.perf_counter() - start)
    print(f"{len(tiles)} tiles of {face}, {megapixels:.1f} Mpx, quality {quality}, 4:4:4, median of {runs}\n")
    print("| encoder | ms per Mpx | time vs the build's | bytes | bytes vs the build's | PSNR dB |")
    print("|---|---|---|---|---|---|")
    base = next(iter(coders))
    for name in coders:
        time_ratio = statistics.median(seconds[name]) / statistics.median(seconds[base])
        size = sum(map(len, coded[name]))
        print(f"| {name} | {1000 * statistics.median(seconds[name]) / megapixels:.1f} | {time_ratio:.2f} | "
              f"{size:,} | {size / sum(map(len, coded[base])):.2f} | {psnr(tiles, coded[name]):.2f} |")


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__.strip().splitlines()[2].strip())
    main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) == 3 else 98)
