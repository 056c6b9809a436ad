// Fixed-capacity ring buffers for plot history. Every buffer is allocated once at its full size,
// so a page left on 50 Hz telemetry for hours holds the same memory as after a minute: the
// oldest sample is overwritten, never appended.

export class RingColumns {
  /** @param {number} capacity samples kept  @param {number} columns values per sample */
  constructor(capacity, columns) {
    this.capacity = capacity;
    this.columns = columns;
    this.data = Array.from({ length: columns }, () => new Float64Array(capacity));
    // Ordered copies handed to the plots; also preallocated, refilled in place on each read.
    this.ordered = Array.from({ length: columns }, () => new Float64Array(capacity));
    this.head = 0;  // next write position
    this.length = 0;
  }

  clear() {
    this.head = 0;
    this.length = 0;
  }

  /** Appends one sample: values[c] for column c. */
  push(values) {
    const h = this.head;
    for (let c = 0; c < this.columns; c++) this.data[c][h] = values[c];
    this.head = (h + 1) % this.capacity;
    if (this.length < this.capacity) this.length++;
  }

  /** The value of column c, i samples back from the newest (0 = newest). */
  back(c, i = 0) {
    if (i >= this.length) return NaN;
    return this.data[c][(this.head - 1 - i + this.capacity) % this.capacity];
  }

  /** Columns oldest-first as views of preallocated arrays (valid until the next toArrays()). */
  toArrays() {
    const n = this.length;
    const start = (this.head - n + this.capacity) % this.capacity;
    const firstPart = Math.min(n, this.capacity - start);
    for (let c = 0; c < this.columns; c++) {
      const src = this.data[c];
      const dst = this.ordered[c];
      dst.set(src.subarray(start, start + firstPart), 0);
      if (firstPart < n) dst.set(src.subarray(0, n - firstPart), firstPart);
    }
    return this.ordered.map((a) => a.subarray(0, n));
  }
}

/** A ring of small integer codes (e.g. gait phases), one Uint8Array per channel. */
export class RingCodes {
  constructor(capacity, channels) {
    this.capacity = capacity;
    this.channels = channels;
    this.t = new Float64Array(capacity);
    this.codes = Array.from({ length: channels }, () => new Uint8Array(capacity));
    this.head = 0;
    this.length = 0;
  }

  clear() {
    this.head = 0;
    this.length = 0;
  }

  push(t, codes) {
    const h = this.head;
    this.t[h] = t;
    for (let c = 0; c < this.channels; c++) this.codes[c][h] = codes[c];
    this.head = (h + 1) % this.capacity;
    if (this.length < this.capacity) this.length++;
  }

  /** Calls fn(t, channelCodes(i)) oldest first; index helpers avoid allocating per sample. */
  forEach(fn) {
    const start = (this.head - this.length + this.capacity) % this.capacity;
    for (let k = 0; k < this.length; k++) {
      const i = (start + k) % this.capacity;
      fn(this.t[i], i);
    }
  }
}
