"""Synthetic photographs as a camera writes them raw: DNG files of a 12-bit RGGB Bayer mosaic.

A linear sRGB frame is seen through a made-up camera (``CAMERA``: its own primaries, a neutral that
is not white, a black level), sampled through the colour filter array, quantised to the sensor's
bits and written with the DNG tags LibRaw reads (CFA pattern, black and white levels, the colour
matrix from XYZ, the white balance as shot, the orientation, the focal length), so that reading it
back right gives the frame again and each step a reader skips shows.
"""

from dataclasses import dataclass

import numpy as np

from ..core.encoding import from_linear

XYZ_TO_SRGB = np.array([[3.2406, -1.5372, -0.4986], [-0.9689, 1.8758, 0.0415], [0.0557, -0.2040, 1.0570]])
CFA_RGGB = (0, 1, 1, 2)  # the 2x2 pattern's colours in row order: R G / G B
ILLUMINANT_D65 = 21  # DNG's CalibrationIlluminant code
PHOTOMETRIC_CFA = 32803


@dataclass(frozen=True)
class Camera:
    """A sensor: ``response`` (3, 3) camera RGB from linear sRGB (each row's sum is the camera's
    response to white, the neutral a white balance divides out), black and white levels in DN."""

    response: tuple = ((0.50, 0.12, 0.02), (0.10, 0.80, 0.10), (0.02, 0.16, 0.62))
    black: int = 256
    white: int = 4095
    model: str = "Relume synthetic camera"
    as_shot: tuple = None  # the white balance recorded (camera RGB of what it took for white); None: right

    @property
    def neutral(self):
        """(3,) camera RGB of white, the largest 1 (DNG's AsShotNeutral)."""
        n = np.asarray(self.response).sum(axis=1)
        return n / n.max()


CAMERA = Camera()


def mosaic(linear, camera=CAMERA, orientation=1):
    """(H', W') uint16 sensor values of a (H, W, 3) linear sRGB frame: the camera's response,
    one colour per photosite (RGGB), its black level added, quantised and clipped at white.
    The frame is as it is to be shown; the sensor holds it turned back (EXIF ``orientation``)."""
    response = np.asarray(camera.response) / np.asarray(camera.response).sum(axis=1).max()
    seen = np.clip(linear, 0, None) @ response.T.astype(np.float32)
    sensor = _unturned(seen, orientation)
    h, w = sensor.shape[:2]
    colour = np.array(CFA_RGGB).reshape(2, 2)[np.arange(h)[:, None] % 2, np.arange(w)[None, :] % 2]
    values = np.take_along_axis(sensor, colour[..., None], axis=2)[..., 0]
    dn = camera.black + values * (camera.white - camera.black)
    return np.clip(np.rint(dn), 0, camera.white).astype(np.uint16)


def write_dng(path, linear, camera=CAMERA, orientation=1, focal_mm=None, focal_plane_px_per_mm=None):
    """Write a (H, W, 3) linear sRGB frame as ``camera`` records it raw into the DNG file ``path``,
    laid out as cameras and Adobe's converter do: a small sRGB preview first, the mosaic in its SubIFD."""
    import tifffile  # only the synthetic camera writes DNG

    xyz_to_camera = np.asarray(camera.response) @ XYZ_TO_SRGB  # DNG's ColorMatrix1
    # DNGVersion, DNGBackwardVersion, UniqueCameraModel, ColorMatrix1, CalibrationIlluminant1, AsShotNeutral,
    # Orientation (and FocalLength, FocalPlaneXResolution in centimetres, FocalPlaneResolutionUnit)
    ifd0 = [(50706, "B", 4, (1, 4, 0, 0)), (50707, "B", 4, (1, 1, 0, 0)), (50708, "s", 0, camera.model),
            (50721, "2i", 9, _rationals(xyz_to_camera.ravel())), (50778, "H", 1, ILLUMINANT_D65),
            (50728, "2I", 3, _rationals(camera.as_shot or camera.neutral)), (274, "H", 1, orientation)]
    if focal_mm:
        ifd0.append((37386, "2I", 1, _rationals([focal_mm])))
    if focal_plane_px_per_mm:
        ifd0 += [(41486, "2I", 1, _rationals([focal_plane_px_per_mm * 10])), (41488, "H", 1, 3)]
    # CFARepeatPatternDim, CFAPattern, CFAPlaneColor, CFALayout, BlackLevel, WhiteLevel
    raw = [(33421, "H", 2, (2, 2)), (33422, "B", 4, CFA_RGGB), (50710, "B", 3, (0, 1, 2)), (50711, "H", 1, 1),
           (50714, "H", 1, camera.black), (50717, "H", 1, camera.white)]
    sensor = mosaic(linear, camera, orientation)
    preview = np.rint(from_linear(np.clip(_unturned(linear, orientation)[::8, ::8], 0, 1), "srgb") * 255)
    with tifffile.TiffWriter(path) as tif:
        tif.write(preview.astype(np.uint8), photometric="rgb", subfiletype=1, subifds=1, metadata=None,
                  extratags=[(*t, True) for t in ifd0])
        tif.write(sensor, photometric=PHOTOMETRIC_CFA, subfiletype=0, metadata=None,
                  extratags=[(*t, True) for t in raw])


def _unturned(frame, orientation):
    """The frame as the sensor held it before the camera's EXIF orientation (1-8) turns it for showing."""
    unturn = {1: lambda f: f, 2: lambda f: f[:, ::-1], 3: lambda f: f[::-1, ::-1], 4: lambda f: f[::-1],
              5: lambda f: f.swapaxes(0, 1), 6: lambda f: np.rot90(f, 1), 7: lambda f: f[::-1, ::-1].swapaxes(0, 1),
              8: lambda f: np.rot90(f, -1)}
    if orientation not in unturn:
        raise ValueError(f"orientation {orientation}: EXIF's are 1 to 8")
    return np.ascontiguousarray(unturn[orientation](frame))


def _rationals(values, scale=1_000_000):
    """TIFF (s)rationals, numerator and denominator in turn."""
    return tuple(v for x in values for v in (int(round(x * scale)), scale))
