// Side-view animation: recompute every glyph's height for the player's frame.
//
// Bound (CustomJS args) by SchematicView:
//   player  the frame slider model (value: frame index k), run in the browser by the play buttons
//   slider  the magnification slider model (value)
//   frames  {f: n_frames * nsent columns of the frame vectors (DOFs, u1..u3), row-major, float32}
//   road    {h: the road profile, heights at x0 + i*dx (meta), float32}
//   road_s  {s: the drawing's road sample positions, axle: the axle (0-2) a sample lies under, or -1}
//   flags   {g: n_frames * nflag flags, row-major (frames.FLAG_COLUMNS: contact1..3, pull1..3, stop1..3)}
//   geom    {y0: base height of every vertex}
//   jac     {v, c, w: the nonzero entries J[v, c] = w of the kinematic rows}
//   meta    {ncol, nsent, nframe, nflag, t0, dt, mode, x0, dx, v (speed): one value each;
//            flight, pull, comp, reb: the state colours (geometry.STATE_COLORS)}
//   label   the Label showing the time or phase
//   multi   the glyph sources with lists of vertices (patches, multi_line): {vi, ys}
//   flat    the glyph sources with one vertex per glyph (circles): {vi, y}
//
// Height of vertex i: y0[i] + magnification * sum_c J[i, c] * f[k, c].
// Looks (frames.restyle does the same in Python): every glyph with a role ro
// (1 wheel outline, 2 tire, 3 bump stop) of axle ax follows that axle's flags.

const m = meta.data;
const nf = m.nframe[0] | 0, nc = m.ncol[0] | 0, ns = m.nsent ? (m.nsent[0] | 0) : nc;
const fr = frames.data.f;
if (nf < 1 || nc < 1 || ns > nc || fr.length < nf * ns) { return; }
const k = Math.max(0, Math.min(nf - 1, Math.round(player.value)));
const mag = slider.value;

// frame vector k: the sent columns (DOFs, u1..u3), then the road samples: u_i under axle i, elsewhere read
// from the profile at x = v*t - s (linear interpolation, as frames.profile_heights)
const f = new Float64Array(nc);
for (let c = 0; c < ns; c++) { f[c] = fr[k * ns + c]; }
const h = road.data.h, rs = road_s.data.s, ra = road_s.data.axle, np = h ? h.length : 0, nd = ns - 3;
if (ns < nc && np > 0 && rs.length >= nc - ns) {
  const x1 = m.v[0] * (m.t0[0] + k * m.dt[0]), x0 = m.x0[0], dx = m.dx[0];
  for (let j = 0; j < nc - ns; j++) {
    if (ra && ra[j] >= 0) { f[ns + j] = f[nd + ra[j]]; continue; }  // under an axle: its input u_i
    const u = (x1 - rs[j] - x0) / dx;
    if (u <= 0) { f[ns + j] = h[0]; continue; }
    if (u >= np - 1) { f[ns + j] = h[np - 1]; continue; }
    const i = Math.floor(u), w = u - i;
    f[ns + j] = h[i] + w * (h[i + 1] - h[i]);
  }
}

const y0 = geom.data.y0;
const y = new Float64Array(y0.length);
for (let i = 0; i < y0.length; i++) { y[i] = y0[i]; }
const jv = jac.data.v, jc = jac.data.c, jw = jac.data.w;
for (let i = 0; i < jv.length; i++) { y[jv[i]] += mag * jw[i] * f[jc[i]]; }

// the flags of frame k restyle the wheels, tires and stops (from the simulation, not the drawing);
// the height loops below emit the change
const g = flags.data.g, ng = m.nflag ? (m.nflag[0] | 0) : 0;
if (g && ng >= 9 && g.length >= nf * ng) {
  const gb = k * ng;
  for (const src of multi.concat(flat)) {
    const d = src.data, ro = d.ro, ax = d.ax, rest = d.base, al = d.alpha;
    const col = d.line !== undefined ? d.line : d.color;
    if (!ro || !ax || !rest || !col) { continue; }
    for (let p = 0; p < ro.length; p++) {
      const a = ax[p] - 1;
      if (ro[p] === 0 || a < 0 || a > 2) { continue; }
      const contact = g[gb + a] > 0.5, pull = g[gb + 3 + a] > 0.5, stop = g[gb + 6 + a];
      if (ro[p] === 1) {
        col[p] = contact ? (pull ? m.pull[0] : rest[p]) : m.flight[0];
      } else if (ro[p] === 2) {
        al[p] = contact ? 1 : 0;  // in flight nothing joins wheel and road
        col[p] = pull ? m.pull[0] : rest[p];
      } else if (ro[p] === 3) {
        col[p] = stop > 0 ? m.comp[0] : (stop < 0 ? m.reb[0] : rest[p]);
      }
    }
  }
}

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

const text = m.mode[0] ? ("phase " + Math.round(360 * k / nf) + "\u00b0")
                       : ("t = " + (m.t0[0] + k * m.dt[0]).toFixed(2) + " s");
// a playing animation tells the server nothing (sync: false); plain objects in the node test have no setv
if (label.setv) { label.setv({text: text}, {sync: false}); } else { label.text = text; }
