"""``storage``: bytes against accuracy for the JPEG tiles' quality and
chroma, per basis: what each choice saves and what it costs at held-out lights."""

import statistics
import sys

from ..make.build import Options
from ..make.quality import CHROMA
from .accuracy import built_row
from .common import Section, held_out_cases, table

QUALITIES = (98, 95, 90)
REFERENCE = (98, "4:4:4")  # the finest choice: every row is measured against it


def storage(ctx):
    """Held-out PSNR and bits per pixel of JPEG tiles at each quality and
    chroma, per stack and basis, against quality 98 with full chroma; then
    the mean and worst change per basis and choice."""
    quick, work = ctx.quick, ctx.work
    cases = held_out_cases(ctx, 2, bits=(8,) if quick else (8, 16))
    rows, changes = [], {}
    for name, stack_dir, test_dir in cases:
        for basis in (("hsh3",) if quick else ("hsh3", "ptm", "lptm")):
            measured = {}
            for quality in QUALITIES:
                for chroma in CHROMA[1:]:  # not 'auto': both, measured
                    options = Options(basis=basis, format="jpg", jpeg_quality=quality, jpeg_chroma=chroma)
                    measured[quality, chroma] = built_row(stack_dir, test_dir, options, work)
            reference = measured[REFERENCE]
            for (quality, chroma), row in measured.items():
                change, ratio = row.db - reference.db, row.bpp / reference.bpp
                changes.setdefault((basis, quality, chroma), []).append((change, ratio))
                rows.append((name, basis, quality, chroma, f"{row.db:.2f}", f"{change:+.3f}", f"{row.bpp:.1f}",
                             f"{ratio:.2f}"))
            print(f"  {name} {basis}: {len(measured)} tile choices", file=sys.stderr)
    summary = [(basis, quality, chroma, f"{statistics.mean(c for c, _ in v):+.3f}", f"{min(c for c, _ in v):+.3f}",
                f"{statistics.mean(r for _, r in v):.2f}") for (basis, quality, chroma), v in changes.items()]
    header = ("stack", "basis", "JPEG quality", "chroma", "held-out PSNR", "dB vs 98 4:4:4", "bits/px",
              "bytes vs 98 4:4:4")
    return (table(header, rows) + "\n\nPer basis and choice, over the stacks:\n\n"
            + table(("basis", "JPEG quality", "chroma", "mean dB change", "worst dB change", "mean bytes ratio"),
                    summary))


STORAGE = Section("storage", storage, "JPEG tile quality and chroma: bytes against held-out accuracy, per basis")
