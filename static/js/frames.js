// Rendered frames: the binary WebSocket messages of docs/api.md ("Rendered frames"). Each is a
// 32-byte little-endian header (magic HXF1, header length, frame number, simulated time, width,
// height, format) followed by the JPEG. parseFrame is pure so it can be checked on its own.

export const FRAME_MAGIC = 'HXF1';
export const FRAME_HEADER_BYTES = 32;
export const FORMAT_JPEG = 1;

/** Parses one binary message; returns {frame, t_s, width, height, format, image: Uint8Array}
 *  or throws with what was wrong (the caller counts bad frames instead of crashing). */
export function parseFrame(buffer) {
  if (!(buffer instanceof ArrayBuffer) || buffer.byteLength < FRAME_HEADER_BYTES) {
    throw new Error(`frame: ${buffer?.byteLength ?? 0} bytes is shorter than the header`);
  }
  const v = new DataView(buffer);
  const magic = String.fromCharCode(v.getUint8(0), v.getUint8(1), v.getUint8(2), v.getUint8(3));
  if (magic !== FRAME_MAGIC) throw new Error(`frame: bad magic ${JSON.stringify(magic)}`);
  const headerLength = v.getUint32(4, true);
  if (headerLength < FRAME_HEADER_BYTES || headerLength > buffer.byteLength) {
    throw new Error(`frame: bad header length ${headerLength}`);
  }
  // A later, longer header stays readable: the image starts at the stated header length.
  return {
    frame: Number(v.getBigUint64(8, true)),
    t_s: v.getFloat64(16, true),
    width: v.getUint16(24, true),
    height: v.getUint16(26, true),
    format: v.getUint8(28),
    image: new Uint8Array(buffer, headerLength),
  };
}

/** Builds a header (tests and the console use it to feed the view a frame). */
export function buildFrame({ frame = 0, t_s = 0, width, height, format = FORMAT_JPEG }, image) {
  const out = new Uint8Array(FRAME_HEADER_BYTES + image.byteLength);
  const v = new DataView(out.buffer);
  for (let i = 0; i < 4; i++) v.setUint8(i, FRAME_MAGIC.charCodeAt(i));
  v.setUint32(4, FRAME_HEADER_BYTES, true);
  v.setBigUint64(8, BigInt(frame), true);
  v.setFloat64(16, t_s, true);
  v.setUint16(24, width, true);
  v.setUint16(26, height, true);
  v.setUint8(28, format);
  out.set(image, FRAME_HEADER_BYTES);
  return out.buffer;
}
