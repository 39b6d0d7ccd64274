// Measuring on a face: millimetres per image pixel, a scale bar's round
// length, a ruler's length. The pixel size is the face's own where it has one
// (pixelSizeInMM: relume build --pixel-size, or Relight's field); else the
// coin's diameter in the collection over the diameter of the face's mask, the
// mask taken as a round coin: approximate, and said so.

const MM_PER_UNIT = { mm: 1, cm: 10, in: 25.4 };
const ROUND = [1, 2, 5]; // a scale bar is 1, 2 or 5 times a power of ten millimetres

/**
 * {mm, approximate} per full-resolution pixel of `face` (face.js's model), `diameter` the
 * coin's {value, unit} from the collection (or null); null where neither tells.
 */
export function pixelSize(face, diameter = null) {
  if (face?.pixelSizeInMM > 0) return { mm: face.pixelSizeInMM, approximate: false };
  const perUnit = MM_PER_UNIT[diameter?.unit?.toLowerCase()];
  if (!perUnit || !(diameter.value > 0) || !(face?.coverage > 0)) return null;
  const pixels = 2 * Math.sqrt((face.coverage * face.width * face.height) / Math.PI); // a disc of the mask's area
  return { mm: (diameter.value * perUnit) / pixels, approximate: true };
}

/** {mm, px}: the longest round length whose bar is at most `maxPx` screen px, at `mmPerPx` mm a screen px. */
export function scaleBar(mmPerPx, maxPx) {
  const most = mmPerPx * maxPx;
  let power = 10 ** Math.floor(Math.log10(most));
  let mm = power;
  for (const k of ROUND) if (k * power <= most) mm = k * power;
  if (mm > most) { power /= 10; mm = 5 * power; } // rounding at an exact power of ten
  return { mm, px: mm / mmPerPx };
}

/** Millimetres between image points `a` and `b` at `mm` a pixel. */
export function distance(a, b, mm) {
  return Math.hypot(b[0] - a[0], b[1] - a[1]) * mm;
}

/** A length as `lang` writes it, in mm with three significant digits ('12.3 mm'), '≈' before an approximate one. */
export function formatLength(mm, lang, approximate = false) {
  const digits = new Intl.NumberFormat(lang, { maximumSignificantDigits: 3 }).format(mm);
  return `${approximate ? '≈\u202f' : ''}${digits}\u00a0mm`;
}
