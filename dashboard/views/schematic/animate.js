// Side-view animation: recompute every glyph's height for the player's frame.
//
// Bound (CustomJS args) by SchematicView:
//   player  the Player widget model (value: frame index k)
//   slider  the magnification slider model (value)
//   frames  {f: n_frames * n_cols frame vectors, row-major, float32}
//   geom    {y0: base height of every vertex}
//   jac     {v, c, w: the nonzero entries J[v, c] = w of the kinematic rows}
//   meta    {ncol, nframe, t0, dt, mode: one value each}
//   label   the Label showing the time or phase
//   multi   the glyph sources with lists of vertices (patches, multi_line): {vi, ys}
//   flat    the glyph sources with one vertex per glyph (circles): {vi, y}
//
// Height of vertex i: y0[i] + magnification * sum_c J[i, c] * f[k, c].

const m = meta.data;
const nf = m.nframe[0] | 0, nc = m.ncol[0] | 0;
const fr = frames.data.f;
if (nf < 1 || nc < 1 || fr.length < nf * nc) { return; }
const k = Math.max(0, Math.min(nf - 1, Math.round(player.value)));
const mag = slider.value;

const y0 = geom.data.y0;
const y = new Float64Array(y0.length);
for (let i = 0; i < y0.length; i++) { y[i] = y0[i]; }
const jv = jac.data.v, jc = jac.data.c, jw = jac.data.w, base = k * nc;
for (let i = 0; i < jv.length; i++) { y[jv[i]] += mag * jw[i] * fr[base + jc[i]]; }

for (const src of multi) {
  const vi = src.data.vi, ys = src.data.ys;
  for (let p = 0; p < vi.length; p++) {
    const idx = vi[p], row = ys[p];
    for (let q = 0; q < idx.length; q++) { row[q] = y[idx[q]]; }
  }
  src.change.emit();
}
for (const src of flat) {
  const vi = src.data.vi, ys = src.data.y;
  for (let p = 0; p < vi.length; p++) { ys[p] = y[vi[p]]; }
  src.change.emit();
}

label.text = m.mode[0] ? ("phase " + Math.round(360 * k / nf) + "\u00b0")
                       : ("t = " + (m.t0[0] + k * m.dt[0]).toFixed(2) + " s");
