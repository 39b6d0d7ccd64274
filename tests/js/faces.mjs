// Face manifests for the tests, as the builder writes them.

/** A Relume face manifest as the builder writes it, for a W x H face, all tiles present. */
export function manifest(width, height, tileSize = 256, absent = () => false) {
  const levels = [];
  const count = Math.ceil(Math.log2(Math.max(width, height))) + 1;
  for (let n = 0; n < count; n++) {
    const f = 2 ** (count - 1 - n);
    const w = Math.ceil(width / f);
    const h = Math.ceil(height / f);
    const cols = Math.ceil(w / tileSize);
    const rows = Math.ceil(h / tileSize);
    const tiles = Array.from({ length: rows }, (_, r) =>
      Array.from({ length: cols }, (_, c) => (absent(n, c, r) ? '0' : '1')).join(''));
    levels.push({ level: n, width: w, height: h, tiles });
  }
  return {
    width, height, format: 'jpg', colorspace: 'rgb',
    relume: {
      basis: 'hsh3', storage: [0, 1, 2, 3, 4, 5, 6, 7, 8], theta_max: 1.56, tile_size: tileSize, overlap: 1, levels,
      layers: {
        relight: { images: Array.from({ length: 9 }, (_, j) => `plane_${j}`), scale: new Array(27).fill(1), bias: new Array(27).fill(0) },
      },
    },
  };
}
