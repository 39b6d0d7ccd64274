"""``bases``: every basis as a build makes it by default, the data-driven
``rbf`` and ``bln`` beside the polynomials: held-out PSNR against the bytes a
visitor downloads and against build time, per stack."""

import sys

from ..make.build import Options
from .accuracy import built_row
from .common import Section, held_out_cases, table

BUILT = ("hsh2", "hsh3", "ptm", "lptm", "rbf", "bln")


def bases(ctx):
    """One default build per stack and basis; the points go to the plots."""
    rows = []
    for name, stack_dir, test_dir in held_out_cases(ctx, 3):
        scored = {}
        for basis in BUILT:
            row = built_row(stack_dir, test_dir, Options(basis=basis), ctx.work)
            scored[basis] = row
            ctx.points.append({"stack": name, "basis": basis, "format": "auto", "db": row.db, "bpp": row.bpp,
                               "seconds": row.seconds})
            print(f"  {name} {basis}: {row.db:.2f} dB, {row.bpp:.1f} bits/px", file=sys.stderr)
        hsh3 = scored["hsh3"]
        for basis, row in scored.items():
            rows.append((name, basis, f"{row.db:.2f}", f"{row.db - hsh3.db:+.2f}", f"{row.bpp:.1f}",
                         f"{row.bpp / hsh3.bpp:.2f}", f"{row.seconds:.2f}", f"{row.seconds / hsh3.seconds:.2f}"))
    return table(("stack", "basis", "held-out PSNR", "dB vs hsh3", "bits/px", "bytes vs hsh3", "build s",
                  "time vs hsh3"), rows)


BASES_SECTION = Section("bases", bases, "every basis, rbf and bln too, built by default: held-out PSNR, bytes, time")
