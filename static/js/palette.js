// Controller colours shared with the rendered view. static/palette.json is written from the
// renderer's palette (sim/render/palette.hpp), so a PID or LCNN joint has the same colour in
// the picture and in the joint grid. Two shapes are understood: the renderer's
// {"colours": {name: {hex}}, "controller": {pid: name, lcnn: name}} and a flat
// {"pid": "#…", "lcnn": "#…"}.

const FALLBACK = { pid: '#4c78a8', lcnn: '#f58518', other: '#a06cc4' };

export function controllerColours(doc) {
  const out = { ...FALLBACK };
  if (!doc || typeof doc !== 'object') return out;
  for (const kind of Object.keys(FALLBACK)) {
    const direct = doc[kind];
    if (typeof direct === 'string') out[kind] = direct;
    else if (direct && typeof direct.hex === 'string') out[kind] = direct.hex;
    const name = doc.controller?.[kind];
    const hex = name && doc.colours?.[name]?.hex;
    if (typeof hex === 'string') out[kind] = hex;
  }
  return out;
}

/** Loads palette.json and sets --colour-pid / --colour-lcnn / --colour-other on the page. */
export async function loadPalette() {
  let doc = null;
  try {
    const res = await fetch('palette.json', { cache: 'no-cache' });
    if (res.ok) doc = await res.json();
  } catch {
    /* offline or missing: the fallback colours still tell the two apart */
  }
  const colours = controllerColours(doc);
  const root = document.documentElement.style;
  for (const [kind, hex] of Object.entries(colours)) root.setProperty(`--colour-${kind}`, hex);
  return colours;
}
