// The atlas pages of an asset exported with --representation wavelet: the wavelet
// representation's stored form (README, "Exported assets") decoded in the browser, the same
// steps as compress::WaveletRepresentation::decodePages (core/src/compress/
// wavelet_representation.cpp): inflate, read the layout and the kept coefficients, scale each
// back by its synthesis norm, invert the 4D lifting transform per chart and write the sRGB
// values into the pages. Written here because no npm package reads Aspect's format; the
// inflate is three.js's own copy of fflate.
import { unzlibSync } from 'three/addons/libs/fflate.module.js';

const SQRT2 = Math.SQRT2;
const damaged = () => new Error('the wavelet is damaged or truncated');

class Reader {
  constructor(bytes) {
    this.bytes = bytes;
    this.at = 0;
  }
  varint() {  // 7 bits a byte, the high bit saying more follow
    let value = 0, scale = 1;
    for (let shift = 0; shift < 56; shift += 7) {
      if (this.at >= this.bytes.length) break;
      const b = this.bytes[this.at++];
      value += (b & 0x7f) * scale;
      scale *= 128;
      if (!(b & 0x80)) return value;
    }
    throw damaged();
  }
  integer(lo, hi) {
    const v = this.varint();
    if (v < lo || v > hi) throw damaged();
    return v;
  }
  signed() {  // zigzag
    const z = this.varint();
    return z % 2 ? -(z + 1) / 2 : z / 2;
  }
  real() {
    if (this.at + 4 > this.bytes.length) throw damaged();
    const view = new DataView(this.bytes.buffer, this.bytes.byteOffset + this.at, 4);
    this.at += 4;
    return view.getFloat32(0, true);
  }
}

// One inverse lifting level along a line of `length` values `stride` apart (the low-pass half
// first): Haar (0) or CDF 5/3 (1), ends mirrored.
function inverseLine(data, start, length, stride, wavelet, x, d) {
  const highs = length >> 1, lows = length - highs;
  for (let k = 0; k < highs; ++k) d[k] = data[start + (lows + k) * stride] * SQRT2;
  const high = (k) => d[Math.min(Math.max(k, 0), highs - 1)];
  if (wavelet === 0) {
    for (let k = 0; k < lows; ++k)
      x[2 * k] = data[start + k * stride] / SQRT2 - (k < highs ? 0.5 * d[k] : 0);
    for (let k = 0; k < highs; ++k) x[2 * k + 1] = x[2 * k] + d[k];
  } else {
    for (let k = 0; k < lows; ++k)
      x[2 * k] = data[start + k * stride] / SQRT2 - 0.25 * (high(k - 1) + high(k));
    for (let k = 0; k < highs; ++k) {
      const right = 2 * k + 2 < length ? x[2 * k + 2] : x[2 * k];
      x[2 * k + 1] = d[k] + 0.5 * (x[2 * k] + right);
    }
  }
  for (let k = 0; k < length; ++k) data[start + k * stride] = x[k];
}

// The boxes of the multi-level transform, finest first.
function levelBoxes(size) {
  const boxes = [];
  let box = size.slice();
  while (box.some((s) => s > 1)) {
    boxes.push(box);
    box = box.map((s) => (s + 1) >> 1);
  }
  return boxes;
}

function inverseTransform(data, size, stride, wavelet, x, d) {
  const boxes = levelBoxes(size);
  for (let b = boxes.length - 1; b >= 0; --b) {
    const box = boxes[b];
    for (let axis = 3; axis >= 0; --axis) {
      const length = box[axis];
      if (length <= 1) continue;
      const e = box.slice();
      e[axis] = 1;
      for (let i0 = 0; i0 < e[0]; ++i0)
        for (let i1 = 0; i1 < e[1]; ++i1)
          for (let i2 = 0; i2 < e[2]; ++i2)
            for (let i3 = 0; i3 < e[3]; ++i3)
              inverseLine(data, i0 * stride[0] + i1 * stride[1] + i2 * stride[2] + i3 * stride[3],
                          length, stride[axis], wavelet, x, d);
    }
  }
}

// norms[l][p]: the norm of what a unit coefficient at p after levels 0 to l becomes when those
// levels are inverted, along one axis of `length` whose box lengths are `lengths`.
function axisNorms(wavelet, lengths, length) {
  const levels = lengths.length;
  const norms = [];
  const line = new Float64Array(length), x = new Float64Array(length), d = new Float64Array(length);
  for (let l = 0; l <= levels; ++l) {
    const positions = l < levels ? lengths[l] : 1;
    const row = new Float64Array(positions);
    for (let p = 0; p < positions; ++p) {
      line.fill(0);
      line[p] = 1;
      for (let t = Math.min(l, levels - 1); t >= 0; --t)
        if (lengths[t] > 1) inverseLine(line, 0, lengths[t], 1, wavelet, x, d);
      let sum = 0;
      for (let i = 0; i < length; ++i) sum += line[i] * line[i];
      row[p] = Math.sqrt(sum);
    }
    norms.push(row);
  }
  return norms;
}

// Each coefficient's synthesis norm (the transform is separable: a product of 1D norms at the
// coefficient's level).
function coefficientWeights(size, stride, count, wavelet) {
  const boxes = levelBoxes(size);
  const levels = boxes.length;
  const highAt = [], norms = [];
  for (let a = 0; a < 4; ++a) {
    highAt.push(new Int32Array(size[a]).fill(levels));
    const lengths = [];
    for (let t = 0; t < levels; ++t) {
      const length = boxes[t][a];
      lengths.push(length);
      if (length <= 1) continue;
      for (let p = (length + 1) >> 1; p < length; ++p) highAt[a][p] = t;
    }
    norms.push(a % 2 === 1 ? norms[a - 1] : axisNorms(wavelet, lengths, size[a]));
  }
  const weights = new Float64Array(count);
  for (let p0 = 0; p0 < size[0]; ++p0)
    for (let p1 = 0; p1 < size[1]; ++p1)
      for (let p2 = 0; p2 < size[2]; ++p2)
        for (let p3 = 0; p3 < size[3]; ++p3) {
          const level = Math.min(highAt[0][p0], highAt[1][p1], highAt[2][p2], highAt[3][p3]);
          weights[p0 * stride[0] + p1 * stride[1] + p2 * stride[2] + p3] =
              norms[0][level][p0] * norms[1][level][p1] * norms[2][level][p2] *
              norms[3][level][p3];
        }
  return weights;
}

const srgbToLinear = (v) => (v <= 0.04045 ? v / 12.92 : Math.pow((v + 0.055) / 1.055, 2.4));
const linearToSrgb = (v) => (v <= 0.0031308 ? v * 12.92 : 1.055 * Math.pow(v, 1 / 2.4) - 0.055);

// Decodes `stored` (the buffer view's bytes) into `layers` pages of `width` x `height` RGBA
// bytes, page p in layer p at its top left: sRGB of (linear colour / colorScale), as the image
// pages hold it. `chartCount` is the extension's. Returns the RGBA bytes.
export function decodeWaveletPages(stored, chartCount, width, height, colorScale) {
  const bytes = new Uint8Array(stored);
  if (bytes.length < 4 || String.fromCharCode(...bytes.subarray(0, 4)) !== 'ASPW')
    throw new Error('the wavelet is not an Aspect wavelet representation');
  const header = new Reader(bytes);
  header.at = 4;
  if (header.varint() !== 1) throw new Error('the wavelet has an unknown version');
  // The inflated size, bounded as the C++ reader bounds it before inflating.
  const size = header.varint();
  const deflated = bytes.subarray(header.at);
  if (size > 2 ** 30 || size > 1032 * deflated.length + 64) throw damaged();
  const body = unzlibSync(deflated);
  if (body.length !== size) throw damaged();
  const r = new Reader(body);
  const wavelet = r.integer(0, 1);
  const step = r.real();
  if (!(step > 0 && step <= 1)) throw damaged();
  if (r.integer(0, chartCount) !== chartCount)
    throw new Error('the wavelet has a different number of charts from the extension');
  const pageCount = r.integer(1, 2048);
  const pageSizes = [];
  for (let p = 0; p < pageCount; ++p) {
    const w = r.integer(1, width), h = r.integer(1, height);
    pageSizes.push([w, h]);
  }
  const out = new Uint8Array(width * height * 4 * pageCount);
  for (let i = 3; i < out.length; i += 4) out[i] = 255;
  for (let c = 0; c < chartCount; ++c) {
    const n = r.integer(0, 1024);
    if (n === 0) continue;
    const m = r.integer(1, 1024);
    r.real();  // the radius: the chart table has it
    const page = r.integer(0, pageCount - 1), x0 = r.varint(), y0 = r.varint();
    const tile = n * m;
    if (x0 + tile > pageSizes[page][0] || y0 + tile > pageSizes[page][1]) throw damaged();
    const empties = r.integer(0, n * n);
    for (let e = 0; e < empties; ++e) r.varint();  // the cell table marks them
    const shape = [n, n, m, m], stride = [n * m * m, m * m, m, 1];
    const count = n * n * m * m;
    const channels = [new Float32Array(count), new Float32Array(count), new Float32Array(count)];
    const weights = coefficientWeights(shape, stride, count, wavelet);
    const kept = r.integer(0, count * 3);
    let index = -1;
    for (let k = 0; k < kept; ++k) {
      index += 1 + r.integer(0, count * 3);
      const q = r.signed();
      if (index >= count * 3 || q === 0 || Math.abs(q) > 2 ** 30) throw damaged();
      const at = Math.floor(index / 3);
      channels[index % 3][at] = Math.sign(q) * (Math.abs(q) + 0.5) * step / weights[at];
    }
    const scratchX = new Float64Array(Math.max(n, m)), scratchD = new Float64Array(Math.max(n, m));
    for (const values of channels) inverseTransform(values, shape, stride, wavelet, scratchX,
                                                    scratchD);
    for (let cy = 0; cy < n; ++cy)
      for (let cx = 0; cx < n; ++cx)
        for (let j = 0; j < m; ++j)
          for (let i = 0; i < m; ++i) {
            const at = cy * stride[0] + cx * stride[1] + j * stride[2] + i;
            const o = ((page * height + y0 + cy * m + j) * width + x0 + cx * m + i) * 4;
            for (let ch = 0; ch < 3; ++ch) {
              const v = channels[ch][at];
              const linear = Number.isFinite(v) ? srgbToLinear(Math.max(v, 0)) : 0;
              out[o + ch] = Math.round(255 * linearToSrgb(Math.min(linear / colorScale, 1)));
            }
          }
  }
  if (r.at !== body.length) throw damaged();
  return out;
}
