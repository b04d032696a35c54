// A PNG reader for the dev scripts and the Node tests: 8-bit RGBA (colour type 6), not interlaced — the
// format of every bundled floor plan (public/maps/). Node has zlib but no image decoder, and a package
// for this one format would be a dependency for 60 lines; anything else is refused by name.
import { inflateSync } from 'node:zlib';

const SIGNATURE = [137, 80, 78, 71, 13, 10, 26, 10];

/** `{ width, height, rgba }` of a PNG file's bytes; throws naming what is not supported. */
export function decodePngRgba(bytes, name = 'the PNG') {
  const b = Buffer.from(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (b.length < 33 || SIGNATURE.some((v, i) => b[i] !== v)) throw new Error(`${name} is not a PNG (no PNG signature)`);
  let pos = 8;
  let width = 0;
  let height = 0;
  const idat = [];
  while (pos + 8 <= b.length) {
    const len = b.readUInt32BE(pos);
    const type = b.toString('latin1', pos + 4, pos + 8);
    const data = b.subarray(pos + 8, pos + 8 + len);
    if (type === 'IHDR') {
      width = data.readUInt32BE(0);
      height = data.readUInt32BE(4);
      const [depth, colour, , , interlace] = data.subarray(8, 13);
      if (depth !== 8 || colour !== 6 || interlace !== 0) {
        throw new Error(`${name} is bit depth ${depth}, colour type ${colour}, interlace ${interlace}; only 8-bit RGBA (type 6), not interlaced, is read here`);
      }
    } else if (type === 'IDAT') idat.push(data);
    else if (type === 'IEND') break;
    pos += 12 + len;
  }
  if (!width || !height) throw new Error(`${name} has no IHDR chunk`);
  const raw = inflateSync(Buffer.concat(idat));
  const stride = width * 4;
  if (raw.length < height * (stride + 1)) throw new Error(`${name}: image data is ${raw.length} bytes, ${height * (stride + 1)} expected`);
  const rgba = new Uint8Array(width * height * 4);
  for (let y = 0; y < height; y++) {
    const filter = raw[y * (stride + 1)];
    const src = y * (stride + 1) + 1;
    const out = y * stride;
    for (let x = 0; x < stride; x++) {
      const a = x >= 4 ? rgba[out + x - 4] : 0;
      const up = y > 0 ? rgba[out - stride + x] : 0;
      const c = y > 0 && x >= 4 ? rgba[out - stride + x - 4] : 0;
      const v = raw[src + x];
      let p;
      if (filter === 0) p = 0;
      else if (filter === 1) p = a;
      else if (filter === 2) p = up;
      else if (filter === 3) p = (a + up) >> 1;
      else if (filter === 4) {
        const e = a + up - c;
        const pa = Math.abs(e - a);
        const pb = Math.abs(e - up);
        const pc = Math.abs(e - c);
        p = pa <= pb && pa <= pc ? a : pb <= pc ? up : c;
      } else throw new Error(`${name}: row ${y} has unknown filter ${filter}`);
      rgba[out + x] = (v + p) & 255;
    }
  }
  return { width, height, rgba };
}
