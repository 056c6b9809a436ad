// A small CSV reader for the job artifacts (numbers, a header row, no quoting: what the
// runners write, docs/data.md).

/** → {header: [names], columns: {name: Float64Array}, rows: n} */
export function parseCsv(text) {
  const lines = text.split(/\r?\n/).filter((l) => l.length);
  if (!lines.length) return { header: [], columns: {}, rows: 0 };
  const header = lines[0].split(',').map((s) => s.trim());
  const n = lines.length - 1;
  const cols = header.map(() => new Float64Array(n));
  for (let r = 0; r < n; r++) {
    const parts = lines[r + 1].split(',');
    for (let c = 0; c < header.length; c++) {
      const v = parts[c];
      cols[c][r] = v === undefined || v === '' ? NaN : Number(v);
    }
  }
  const columns = {};
  header.forEach((name, c) => {
    columns[name] = cols[c];
  });
  return { header, columns, rows: n };
}
