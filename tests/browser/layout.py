"""What a reader sees, measured in the page: the checks test_layout.py runs in Chromium.

axe-core and the Nu checker pass pages that still read badly: a table cut off in a
scroller, text inside an SVG at 7 px, a robot half out of its viewer. Each check here
is one `page.evaluate` returning what it found, so a failure lists every offender.
"""

from __future__ import annotations

READABLE_PX = 11.0
"""The smallest SVG text a page may render, in CSS px."""
AA_NORMAL, AA_LARGE = 4.5, 3.0
"""WCAG 2 AA contrast for normal text and for large text (24 px, or 18.66 px bold)."""

OVERFLOW = """() => {
  const W = document.documentElement.clientWidth, out = [];
  if (document.documentElement.scrollWidth > W)
    out.push(`the page scrolls sideways: ${document.documentElement.scrollWidth} px in ${W}`);
  for (const el of document.body.querySelectorAll('*')) {
    if (el.closest('svg')) continue;  // an SVG's drawing: the text checks look inside
    const s = getComputedStyle(el);
    if (s.display === 'inline' || s.display === 'contents' || !el.clientWidth) continue;
    if (el.scrollWidth <= el.clientWidth + 1) continue;
    if (s.overflowX === 'auto' || s.overflowX === 'scroll') continue;  // by design
    out.push(`${el.tagName.toLowerCase()}${el.id ? '#' + el.id : ''}.${el.className}: ` +
      `content ${el.scrollWidth} px in a ${el.clientWidth}-px box (overflow-x ${s.overflowX})`);
  }
  return out;
}"""  # noqa: E501
"""Horizontal page scroll, and every element whose content is wider than its box
without scrolling by design (overflow-x auto or scroll: code blocks, wide tables,
posters on a phone)."""

TABLES_FIT = """() => [...document.querySelectorAll('table')]
  .map(t => [t.closest('[aria-labelledby]') || t.parentElement, t])
  .filter(([box, t]) => t.offsetWidth > box.clientWidth + 1)
  .map(([box, t]) => `${t.className}: ${t.offsetWidth} px wide in a ${box.clientWidth}-px column`)"""  # noqa: E501
"""Tables wider than their column: on a wide screen none may hide its last columns in a
scroller."""

SVG_TEXT = """([readable, normal, large]) => {
  const rgba = c => { const m = /rgba?\\(([^)]+)\\)/.exec(c); if (!m) return null;
    const v = m[1].split(/[\\s,\\/]+/).filter(Boolean).map(Number);
    return [v[0], v[1], v[2], v.length > 3 ? v[3] : 1]; };
  const over = (top, a, under) => top.map((c, i) => i < 3 ? c * a + under[i] * (1 - a) : 1);
  const lum = c => { const f = v => { v /= 255; return v <= 0.03928 ? v / 12.92 : ((v + 0.055) / 1.055) ** 2.4; };
    return 0.2126 * f(c[0]) + 0.7152 * f(c[1]) + 0.0722 * f(c[2]); };
  const ratio = (a, b) => { const [x, y] = [lum(a), lum(b)].sort((p, q) => q - p); return (x + 0.05) / (y + 0.05); };
  const shown = el => { for (let a = el; a; a = a.parentElement) {
      const s = getComputedStyle(a); if (s.display === 'none' || s.visibility === 'hidden') return false; }
    return true; };
  const alpha = (el, svg) => { let a = 1; for (let e = el; e && e !== svg.parentElement; e = e.parentElement)
      a *= Number(getComputedStyle(e).opacity); return a; };
  const page = el => { for (let a = el; a; a = a.parentElement) {
      const c = rgba(getComputedStyle(a).backgroundColor); if (c && c[3] > 0) return c; }
    return rgba(getComputedStyle(document.documentElement).backgroundColor) || [255, 255, 255, 1]; };
  const out = []; let checked = 0;
  for (const svg of document.querySelectorAll('svg')) {
    if (!shown(svg)) continue;
    const view = svg.getBoundingClientRect();
    const shapes = [...svg.querySelectorAll('rect, circle, ellipse, polygon, path')];
    for (const t of svg.querySelectorAll('text')) {
      const r = t.getBoundingClientRect();
      if (!r.width || !shown(t)) continue;
      if (r.right <= view.left || r.left >= view.right || r.bottom <= view.top || r.top >= view.bottom)
        continue;  // outside the viewBox: not on screen
      checked++;
      const st = getComputedStyle(t), m = t.getScreenCTM(), px = parseFloat(st.fontSize) * Math.hypot(m.a, m.b);
      const name = `${svg.id || svg.getAttribute('class')}: "${t.textContent.trim().slice(0, 40)}"`;
      if (px < readable - 0.05) out.push(`${name} renders at ${px.toFixed(1)} px`);
      // what is painted behind the text's middle: the page, then each shape before it
      const bb = t.getBBox(), mid = new DOMPoint(bb.x + bb.width / 2, bb.y + bb.height / 2).matrixTransform(m);
      let behind = page(svg);
      for (const sh of shapes) {
        if (t.compareDocumentPosition(sh) & Node.DOCUMENT_POSITION_FOLLOWING) break;
        const s = getComputedStyle(sh), fill = rgba(s.fill);
        if (!fill || !shown(sh)) continue;
        const ctm = sh.getScreenCTM();
        if (!ctm || !(ctm.a * ctm.d - ctm.b * ctm.c)) continue;  // squashed flat: paints nothing
        if (!sh.isPointInFill(mid.matrixTransform(ctm.inverse()))) continue;
        behind = over(fill, fill[3] * Number(s.fillOpacity) * alpha(sh, svg), behind);
      }
      const fill = rgba(st.fill);
      if (!fill) { out.push(`${name} has no plain fill (${st.fill})`); continue; }
      const ink = over(fill, fill[3] * Number(st.fillOpacity) * alpha(t, svg), behind);
      const bold = Number(st.fontWeight) >= 700, need = px >= 24 || (bold && px >= 18.66) ? large : normal;
      const c = ratio(ink, behind);
      if (c < need) out.push(`${name} has contrast ${c.toFixed(2)} (needs ${need}): ` +
        `rgb(${ink.slice(0, 3).map(Math.round)}) on rgb(${behind.slice(0, 3).map(Math.round)})`);
    }
  }
  return {checked, problems: out};
}"""  # noqa: E501
"""Every SVG text on screen: its rendered size (font size times the SVG's scale) and its
contrast against what is painted behind its middle (the page's background, then each
filled shape before it in paint order that covers that point, composited with its
opacity). axe-core does not look at text inside SVG."""

_GEOM_POINTS = """() => {
  const svg = document.querySelector('.z2r-stage svg'), out = [];
  for (const el of svg.querySelectorAll('[id^="hero-geom-"]')) {
    const m = el.getScreenCTM(), k = Math.hypot(m.a, m.b);
    const line = el.tagName === 'line';
    const pts = line ? [[el.x1, el.y1], [el.x2, el.y2]] : [[el.cx, el.cy]];
    const r = line ? parseFloat(getComputedStyle(el).strokeWidth) / 2 : el.r.baseVal.value;
    for (const [x, y] of pts) {
      const p = new DOMPoint(x.baseVal.value, y.baseVal.value).matrixTransform(m);
      out.push({id: el.id, x: p.x, y: p.y, r: r * k});
    }
  }
  return out;
}"""  # noqa: E501
"""Each of the robot's geoms as drawn now, in CSS px: a line's end points and a
circle's centre, each with its pad (half the line's stroke, the circle's radius)."""

_OUTSIDE = f"""(label) => {{
  const box = document.querySelector('.z2r-stage svg').getBoundingClientRect(), out = [];
  for (const p of ({_GEOM_POINTS})()) {{
    if (p.x - p.r < box.left - 0.5 || p.x + p.r > box.right + 0.5 ||
        p.y - p.r < box.top - 0.5 || p.y + p.r > box.bottom + 0.5)
      out.push(`${{label}}: ${{p.id}} at (${{Math.round(p.x - box.left)}}, ` +
        `${{Math.round(p.y - box.top)}}) in a ${{Math.round(box.width)}}x${{Math.round(box.height)}} viewer`);
  }}
  return out;
}}"""  # noqa: E501
"""The robot's geoms (a line's end points padded by half its stroke, a circle padded by
its radius) that reach outside the viewer's box as it is drawn now."""

GEOMS_IN_VIEW = f"""() => {{
  const outside = {_OUTSIDE}, scrub = document.querySelector('.z2r-player [data-act="scrub"]');
  const out = [], last = Number(scrub.max);
  for (let i = 0; i <= last; i++) {{
    scrub.value = String(i);
    scrub.dispatchEvent(new Event('input'));
    out.push(...outside(`step ${{i}}`));
  }}
  return {{frames: last + 1, outside: out}};
}}"""  # noqa: E501
"""Every frame of the recorded episode, drawn by scrubbing to it, by _OUTSIDE."""

GEOMS_IN_VIEW_LIVE = f"""async (shoveAt) => {{
  const outside = {_OUTSIDE}, p = Z2RPlayer.players[0], out = [];
  let frames = 0;
  await p.sim.run(p.rec.episode_steps, () => {{
    if (p.sim.t === shoveAt) p.sim.shove(1);
    p.show(p.sim.frame());
    frames++;
    out.push(...outside(`live step ${{p.sim.t}}`));
  }});
  return {{frames, outside: out}};
}}"""
"""Live play, one control step at a time from the hero's start, shoved once, every frame
checked by _OUTSIDE."""

SWEEP = f"""() => {{
  const points = {_GEOM_POINTS}, scrub = document.querySelector('.z2r-player [data-act="scrub"]');
  let left = Infinity, right = -Infinity, top = Infinity, bottom = -Infinity;
  for (let i = 0; i <= Number(scrub.max); i++) {{
    scrub.value = String(i);
    scrub.dispatchEvent(new Event('input'));
    for (const p of points()) {{
      left = Math.min(left, p.x - p.r); right = Math.max(right, p.x + p.r);
      top = Math.min(top, p.y - p.r); bottom = Math.max(bottom, p.y + p.r);
    }}
  }}
  const box = document.querySelector('.z2r-stage svg').getBoundingClientRect();
  return {{sweep: [right - left, bottom - top], viewer: [box.width, box.height]}};
}}"""  # noqa: E501
"""Where the robot's geoms reach over every frame of the recorded episode (scrubbed
to each), and the viewer's size, in CSS px: how much of the view the motion fills."""

GEOM_AT = f"""(ids) => {{
  const points = {_GEOM_POINTS}, scrub = document.querySelector('.z2r-player [data-act="scrub"]');
  const out = [];
  for (let i = 0; i <= Number(scrub.max); i++) {{
    scrub.value = String(i);
    scrub.dispatchEvent(new Event('input'));
    const all = points();
    out.push(ids.map(id => all.filter(q => q.id === id).map(q => [q.x, q.y])));
  }}
  return out;
}}"""  # noqa: E501
"""Per frame of the recorded episode, where the drawn points of each geom of `ids`
are (a line's two ends, a circle's centre), in CSS px."""

FIGURES = (
    "figure.poster, .z2r-player, .z2r-stage, .z2r-gait-poster, .z2r-snapshots-poster"
)
"""A poster's figure, the player and each of the player's drawings."""
STAGE_DRAWINGS = """() => [...document.querySelectorAll('.z2r-stage > svg')]
  .map(svg => svg.id + (getComputedStyle(svg).display === 'none' ? ' (hidden)' : ''))"""
"""The drawings the player's stage holds, each id marked where it is not shown: with JS
on, the wide filmstrip alone, which the player moves (its phone drawing removed)."""
FIGURES_FIT = """(selector) => [...document.querySelectorAll(selector)]
  .filter(el => el.clientWidth && el.scrollWidth > el.clientWidth + 1)
  .map(el => `${el.className.split(' ')[0]}${el.id ? '#' + el.id : ''}: ` +
    `${el.scrollWidth} px of drawing in a ${el.clientWidth}-px box`)"""
"""Every figure of `selector` (FIGURES, say) whose drawing is wider than its box: a
figure redraws for a narrow column, it never scrolls sideways (unlike OVERFLOW, a
scroller by design does not excuse it)."""

CODE_FITS = """() => [...document.querySelectorAll('.chapter-body pre')]
  .filter(el => !el.closest('.log') && el.scrollWidth > el.clientWidth + 1)
  .map(el => `code "${el.textContent.trim().slice(0, 40)}": ` +
    `${el.scrollWidth} px of text in a ${el.clientWidth}-px box`)"""
"""Code wider than its box on a wide screen, where code takes the room beside the prose
(a log is the run's output verbatim, and scrolls)."""

PLAYER_SPAN = """() => {
  const root = document.querySelector('.z2r-player');
  root.scrollIntoView({block: 'start'});
  const drawing = root.querySelector('.z2r-stage svg').getBoundingClientRect();
  const parts = [...root.querySelectorAll('.z2r-controls, .z2r-readouts')]
    .map(el => el.getBoundingClientRect());
  return {top: drawing.top, bottom: Math.max(drawing.bottom, ...parts.map(r => r.bottom)),
    drawing: [drawing.width, drawing.height], viewport: innerHeight};
}"""  # noqa: E501
"""The player scrolled to the top of the window: where its drawing starts, and where the
lowest of the drawing, the transport and the readouts ends, in CSS px."""

CAPTIONS_STAY = """() => [...document.querySelectorAll('.table-wrap')]
  .filter(wrap => wrap.scrollWidth > wrap.clientWidth + 1)
  .map(wrap => {
    wrap.scrollLeft = wrap.scrollWidth;  // to its far end, as a reader swipes
    const box = wrap.getBoundingClientRect();
    const c = wrap.querySelector('caption').getBoundingClientRect();
    const out = c.left < box.left - 1 || c.right > box.right + 1 ?
      `${wrap.getAttribute('aria-labelledby')}: scrolled to its end, the caption spans ` +
      `${Math.round(c.left - box.left)} to ${Math.round(c.right - box.left)} px ` +
      `of a ${Math.round(box.width)}-px scroller` : null;
    wrap.scrollLeft = 0;
    return out;
  }).filter(Boolean)"""  # noqa: E501
"""Each table that scrolls sideways, scrolled to its far end: its caption must still be
wholly in view (a caption that scrolls away with its table leaves a reader with numbers
and no heading)."""

GAUGE = """() => {
  const svg = document.querySelector('.z2r-stage svg'), box = svg.getBoundingClientRect();
  const scrub = document.querySelector('.z2r-player [data-act="scrub"]'), out = [];
  const drawn = el => getComputedStyle(el).display === 'none' ? null : el.getBoundingClientRect();
  const seen = r => Math.max(0, Math.min(r.right, box.right) - Math.max(r.left, box.left));
  const at = i => { scrub.value = String(i); scrub.dispatchEvent(new Event('input'));
    const bar = svg.querySelector('#hero-progress'), text = svg.querySelector('#hero-distance');
    return {bar: bar && drawn(bar), text: text && drawn(text)}; };
  const first = at(0), last = at(Number(scrub.max));
  for (const [name, r] of [['progress bar', last.bar], ['distance readout', last.text]]) {
    if (r && r.width && (r.left < box.left - 0.5 || r.right > box.right + 0.5 ||
              r.top < box.top - 0.5 || r.bottom > box.bottom + 0.5))
      out.push(`the close-up's ${name} at (${Math.round(r.left - box.left)}, ` +
        `${Math.round(r.top - box.top)})-(${Math.round(r.right - box.left)}, ` +
        `${Math.round(r.bottom - box.top)}) is outside its ${Math.round(box.width)}x` +
        `${Math.round(box.height)} window`);
  }
  if (last.bar && seen(last.bar) < seen(first.bar) + 20)
    out.push(`the close-up's progress bar does not move: ${seen(first.bar).toFixed(1)} ` +
      `px of it in view at the first step, ${seen(last.bar).toFixed(1)} px at the last`);
  return {bar: !!last.bar, problems: out};
}"""  # noqa: E501
"""The close-up's gauge, for a robot that travels: scrubbed to the episode's first and
last step, the part of the progress bar in view grows by more than 20 px and, with the
distance readout, is drawn inside the window at the last (for a robot with no distance
the gauge is absent, and so is any problem)."""
