// The two canvas views of the site: the plan (x right, y up) and a side elevation (x or y against z,
// with the floor slabs). Both draw from the same state object app.js keeps (see there).

import { covBlocks, ellipse95, niceAtLeast, niceStep } from "./geometry.js";
import { drawZones } from "./zones.js";

const SYNC_COLOUR = { ok: "#2e9d4f", stale: "#e0791a", unknown: "#8a8f98" };
const ALERT_RED = "#e0263a";

/**
 * How a tag-anchor link is drawn by the class the server's NLOS model gave it (fix.channel.links):
 * the hues of the sync and alert colours, lighter so that a thin line reads on the dark plan, and a
 * dash per class so that LOS and NLOS differ without telling red from green. app.js builds the
 * legend from this.
 */
export const LINK_STYLE = {
  los: { colour: "#4cc274", dash: [], label: "LOS" },
  nlos: { colour: "#ff5566", dash: [6, 4], label: "NLOS" },
  mp: { colour: "#ffa044", dash: [2, 3], label: "multipath" },
};
const LINK_OTHER = { colour: "#8a8f98", dash: [2, 3] }; // a class this view does not know

/**
 * Maps a world rectangle onto a canvas, world "up" drawn up. The horizontal scale may exceed the
 * vertical one by up to `stretch` (1 = true shape) so that a tall, narrow building still fills a wide
 * elevation panel.
 */
class Frame {
  constructor(canvas, [u0, v0, u1, v1], pad = [36, 36, 36, 36], stretch = 1) {
    const [pl, pr, pt, pb] = pad; // left, right, top, bottom, px
    this.ctx = canvas.getContext("2d");
    const dpr = window.devicePixelRatio || 1;
    const w = canvas.clientWidth,
      h = canvas.clientHeight;
    if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
      canvas.width = Math.round(w * dpr);
      canvas.height = Math.round(h * dpr);
    }
    this.ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    this.w = w;
    this.h = h;
    const fitU = Math.max((w - pl - pr) / (u1 - u0 || 1), 1e-6);
    const fitV = Math.max((h - pt - pb) / (v1 - v0 || 1), 1e-6);
    this.sv = Math.min(fitU, fitV);
    this.su = Math.min(fitU, this.sv * stretch);
    this.ox = pl + (w - pl - pr - this.su * (u1 - u0)) / 2 - this.su * u0;
    this.oy = pt + (h - pt - pb + this.sv * (v1 - v0)) / 2 + this.sv * v0;
    // what is visible: the asked box grown to the panel's shape
    this.box = [
      (pl - this.ox) / this.su,
      (this.oy - h + pb) / this.sv,
      (w - pr - this.ox) / this.su,
      (this.oy - pt) / this.sv,
    ];
    this.area = [pl, 0, w - pl, h - pb]; // clip: not over the axis labels (left, bottom)
  }
  /** Restricts drawing to the plotted area (until ctx.restore()). */
  clip() {
    this.ctx.save();
    this.ctx.beginPath();
    this.ctx.rect(...this.area);
    this.ctx.clip();
  }
  px(u) {
    return this.ox + this.su * u;
  }
  py(v) {
    return this.oy - this.sv * v;
  }
}

const decimals = (step) => Math.max(0, Math.ceil(-Math.log10(step) - 1e-9));

/** Grid lines and labels in metres, at least ~45 px apart on each axis. */
function grid(f) {
  const { ctx } = f;
  const [u0, v0, u1, v1] = f.box;
  // labels at least 45 px apart across, 24 px up; one step for both axes when the scales agree
  let stepU = niceAtLeast(45 / f.su),
    stepV = niceAtLeast(24 / f.sv);
  if (Math.abs(f.su - f.sv) < 1e-9 * f.su) stepU = stepV = Math.max(stepU, stepV);
  const ticks = (lo, hi, step) => {
    const out = [];
    for (let i = Math.ceil(lo / step - 1e-9); i * step <= hi + 1e-9; i++) out.push(i * step);
    return out;
  };
  ctx.lineWidth = 1;
  ctx.strokeStyle = "rgba(140,160,190,0.14)";
  ctx.beginPath();
  for (const u of ticks(u0, u1, stepU)) {
    ctx.moveTo(f.px(u), f.py(v0));
    ctx.lineTo(f.px(u), f.py(v1));
  }
  for (const v of ticks(v0, v1, stepV)) {
    ctx.moveTo(f.px(u0), f.py(v));
    ctx.lineTo(f.px(u1), f.py(v));
  }
  ctx.stroke();
  ctx.fillStyle = "#7d8899";
  ctx.font = "10px system-ui, sans-serif";
  ctx.textAlign = "center";
  for (const u of ticks(u0, u1, stepU)) ctx.fillText(u.toFixed(decimals(stepU)), f.px(u), f.py(v0) + 13);
  ctx.textAlign = "right";
  for (const v of ticks(v0, v1, stepV)) ctx.fillText(v.toFixed(decimals(stepV)), f.px(u0) - 5, f.py(v) + 3);
}

/** The drawn area faintly, the site volume's outline ([u0, v0, u1, v1]) firmly. */
function outline(f, volume) {
  const box = (u0, v0, u1, v1) => [f.px(u0), f.py(v1), f.su * (u1 - u0), f.sv * (v1 - v0)];
  f.ctx.fillStyle = "rgba(60,80,110,0.12)";
  f.ctx.fillRect(...box(...f.box));
  if (!volume) return;
  f.ctx.fillStyle = "rgba(60,80,110,0.14)";
  f.ctx.fillRect(...box(...volume));
  f.ctx.strokeStyle = "#5a6b85";
  f.ctx.lineWidth = 1.5;
  f.ctx.strokeRect(...box(...volume));
}

function ellipse(f, u, v, block, colour) {
  if (!block) return;
  const e = ellipse95(...block);
  const { ctx } = f;
  const px = 1 / Math.min(f.su, f.sv); // at least a pixel across
  ctx.save();
  // in world units: the path is fixed when added, so the stroke width is not scaled by this
  ctx.translate(f.px(u), f.py(v));
  ctx.scale(f.su, -f.sv);
  ctx.beginPath();
  ctx.ellipse(0, 0, Math.max(e.major, px), Math.max(e.minor, px), e.angle, 0, 2 * Math.PI);
  ctx.restore();
  ctx.fillStyle = colour + "33";
  ctx.fill();
  ctx.strokeStyle = colour + "aa";
  ctx.lineWidth = 1;
  ctx.stroke();
}

function anchorMark(f, u, v, a, dim) {
  const { ctx } = f;
  const x = f.px(u),
    y = f.py(v);
  ctx.globalAlpha = dim ? 0.3 : 1;
  ctx.beginPath();
  ctx.moveTo(x, y - 7);
  ctx.lineTo(x + 6.5, y + 5);
  ctx.lineTo(x - 6.5, y + 5);
  ctx.closePath();
  ctx.fillStyle = SYNC_COLOUR[a.sync] || SYNC_COLOUR.unknown;
  ctx.fill();
  ctx.strokeStyle = "#0d1117";
  ctx.lineWidth = 1;
  ctx.stroke();
  ctx.globalAlpha = 1;
}

/** Anchors seen on top of each other (stacked floors) share one label; a stale one is drawn last. */
function drawAnchors(f, st, pick) {
  const groups = new Map();
  for (const a of st.anchors.values()) {
    const [u, v] = pick(a);
    const key = `${Math.round(f.px(u) / 6)},${Math.round(f.py(v) / 6)}`;
    if (!groups.has(key)) groups.set(key, { u, v, list: [] });
    groups.get(key).list.push(a);
  }
  const { ctx } = f;
  ctx.font = "10px system-ui, sans-serif";
  ctx.textAlign = "left";
  for (const { u, v, list } of groups.values()) {
    list.sort(
      (a, b) =>
        Number(a.sync === "stale") - Number(b.sync === "stale") ||
        Number(!onOtherFloor(st, b.floor)) - Number(!onOtherFloor(st, a.floor)),
    );
    for (const a of list) anchorMark(f, u, v, a, onOtherFloor(st, a.floor));
    const shown = list.filter((a) => !onOtherFloor(st, a.floor));
    const ids = (shown.length ? shown : list)
      .map((a) => a.id)
      .sort((a, b) => a.localeCompare(b, undefined, { numeric: true }));
    const label = ids.length > 3 ? `${ids[0]} +${ids.length - 1}` : ids.join(" ");
    ctx.fillStyle = shown.length ? "#b9c3d3" : "rgba(185,195,211,0.35)";
    const right = f.px(u) > f.w - 90; // near the right edge the label goes to the left of the mark
    ctx.textAlign = right ? "right" : "left";
    ctx.fillText(label, f.px(u) + (right ? -9 : 8), f.py(v) + (right ? -6 : 4));
  }
}

function tagMark(f, u, v, tag, st) {
  const { ctx } = f;
  const x = f.px(u),
    y = f.py(v);
  const alert = Boolean(tag.alert);
  const colour = alert ? ALERT_RED : tag.colour;
  if (tag.alert === "lost") {
    ctx.beginPath();
    ctx.setLineDash([3, 3]);
    ctx.arc(x, y, 19, 0, 2 * Math.PI);
    ctx.strokeStyle = ALERT_RED;
    ctx.lineWidth = 1.5;
    ctx.stroke();
    ctx.setLineDash([]);
  }
  if (alert) {
    const on = Math.floor(st.now / 400) % 2 === 0;
    ctx.beginPath();
    ctx.arc(x, y, on ? 15 : 10, 0, 2 * Math.PI);
    ctx.strokeStyle = ALERT_RED;
    ctx.lineWidth = on ? 3 : 1.5;
    ctx.stroke();
  }
  if (st.selected === tag.id) {
    ctx.beginPath();
    ctx.arc(x, y, 11, 0, 2 * Math.PI);
    ctx.strokeStyle = "#ffffff";
    ctx.lineWidth = 2;
    ctx.stroke();
  }
  ctx.beginPath();
  ctx.arc(x, y, 6, 0, 2 * Math.PI);
  ctx.fillStyle = colour;
  ctx.fill();
  ctx.strokeStyle = "#0d1117";
  ctx.lineWidth = 1.5;
  ctx.stroke();
}

// Label spots around a mark (dx, dy of the text's left baseline, px), tried in order.
const SPOTS = [
  [9, -7],
  [9, 16],
  [-9, -7],
  [-9, 16],
  [9, 4],
  [-9, 4],
];

/**
 * Tag labels after all marks, most important first (alerts, then the selected floor), each at the
 * first spot around its mark that overlaps no label placed before; a dimmed tag with no free spot
 * goes unlabelled.
 */
function drawLabels(f, items) {
  const { ctx } = f;
  ctx.font = "bold 12px system-ui, sans-serif";
  ctx.lineWidth = 3;
  const placed = [];
  const hits = (r) =>
    placed.some((q) => r.x < q.x + q.w && q.x < r.x + r.w && r.y < q.y + q.h && q.y < r.y + r.h);
  for (const it of items) {
    const w = ctx.measureText(it.text).width,
      h = 13;
    let spot = null;
    for (const [dx, dy] of SPOTS) {
      const r = { x: dx > 0 ? it.x + dx : it.x + dx - w, y: it.y + dy - 10, w, h };
      if (!hits(r) && r.x >= 0 && r.x + w <= f.w) {
        spot = r;
        break;
      }
    }
    if (!spot && it.dim) continue;
    spot ||= { x: it.x + 9, y: it.y - 17, w, h };
    placed.push(spot);
    ctx.globalAlpha = it.dim ? 0.35 : 1;
    ctx.textAlign = "left";
    ctx.strokeStyle = "rgba(13,17,23,0.85)";
    ctx.strokeText(it.text, spot.x, spot.y + 10);
    ctx.fillStyle = it.alert ? "#ff8a95" : "#e9eef6";
    ctx.fillText(it.text, spot.x, spot.y + 10);
  }
  ctx.globalAlpha = 1;
}

/** The trail fades towards its old end; drawn as a few paths of one alpha each (cheap for many tags). */
function trail(f, points, pick, colour, alpha) {
  const { ctx } = f;
  const n = points.length;
  if (n < 2) return;
  const pieces = Math.min(6, n - 1);
  ctx.strokeStyle = colour;
  ctx.lineWidth = 2;
  ctx.lineCap = ctx.lineJoin = "round";
  for (let k = 0; k < pieces; k++) {
    const i0 = Math.floor((k * (n - 1)) / pieces),
      i1 = Math.floor(((k + 1) * (n - 1)) / pieces);
    ctx.globalAlpha = alpha * (0.1 + 0.6 * ((k + 1) / pieces));
    ctx.beginPath();
    for (let i = i0; i <= i1; i++) {
      const [u, v] = pick(points[i]);
      // brk: not joinable to the point before (the demo's loop, a silent tag; geometry.js trailJoins)
      if (i === i0 || points[i].brk) ctx.moveTo(f.px(u), f.py(v));
      else ctx.lineTo(f.px(u), f.py(v));
    }
    ctx.stroke();
  }
  ctx.globalAlpha = alpha;
}

/**
 * The trails as drawn, split where they are broken: [{tag, segments: [[[t, x, y, z], ...], ...]}]
 * (t relative to the newest fix, 0.01 s; metres, 0.01 m), for the tests. Written at most once a
 * second: it is a few tens of kB.
 */
function recordTrails(canvas, st) {
  if (st.now - (canvas._trailsAt ?? -Infinity) < 1000) return;
  canvas._trailsAt = st.now;
  const r = (v) => Math.round(v * 100) / 100;
  const out = [];
  for (const tag of st.tags.values()) {
    const segments = [];
    for (const p of tag.trail) {
      if (!segments.length || p.brk) segments.push([]);
      segments[segments.length - 1].push([r(p.t - st.latestT), r(p.x), r(p.y), r(p.z)]);
    }
    out.push({ tag: tag.id, segments });
  }
  canvas.dataset.trails = JSON.stringify(out);
}

/** Tags on a floor other than the selected one are drawn faint (as are their trails). */
function onOtherFloor(st, floor) {
  return st.floor !== "all" && floor !== st.floor;
}

/**
 * Thin lines from tags to the anchors of their latest fix's channel.links. Only the selected tag's
 * links are drawn unless st.showLinks (the "links" toggle) is on: every tag's links at once are a
 * web (six tags and eight anchors already make 48 crossing lines) in which no one link can be
 * followed, and the selected tag is the one being looked at. A link is dimmed as its ends are (tag
 * or anchor on another floor). Returns what was drawn, in canvas px, for the tests.
 */
function drawLinks(f, st, pick) {
  const { ctx } = f;
  const drawn = [];
  const tags = [...st.tags.values()]
    .filter((t) => Array.isArray(t.fix?.channel?.links) && (st.showLinks || st.selected === t.id))
    .sort((a, b) => Number(a.id === st.selected) - Number(b.id === st.selected)); // selected on top
  ctx.save();
  ctx.lineWidth = 1.25;
  ctx.lineCap = "butt";
  for (const tag of tags) {
    const [u, v] = pick(tag.fix);
    const tagDim = onOtherFloor(st, tag.fix.floor);
    for (const link of tag.fix.channel.links) {
      const a = st.anchors.get(link?.anchor);
      if (!a) continue;
      const [au, av] = pick(a);
      if (!Number.isFinite(au) || !Number.isFinite(av)) continue;
      const dim = tagDim || onOtherFloor(st, a.floor);
      const style = LINK_STYLE[link.class] || LINK_OTHER;
      const x0 = f.px(u),
        y0 = f.py(v),
        x1 = f.px(au),
        y1 = f.py(av);
      ctx.globalAlpha = tagDim ? 0.22 : dim ? 0.3 : 0.85;
      ctx.strokeStyle = style.colour;
      ctx.setLineDash(style.dash);
      ctx.beginPath();
      ctx.moveTo(x0, y0);
      ctx.lineTo(x1, y1);
      ctx.stroke();
      const px = [x0, y0, x1, y1].map((c) => Math.round(c * 10) / 10);
      drawn.push({ tag: tag.id, anchor: a.id, class: String(link.class), dim, px });
    }
  }
  ctx.restore();
  return drawn;
}

/** The drawn links as the canvas's data-links (JSON), written only when they change. */
function recordLinks(canvas, drawn) {
  const text = JSON.stringify(drawn);
  if (canvas.dataset.links !== text) canvas.dataset.links = text;
}

/** Draws the tags; returns their labels ({tag, text, age}) for the canvas's data-labels. */
function drawTags(f, st, pick, covKey, withFloor) {
  const { ctx } = f;
  const rank = (t) => (t.alert ? 0 : onOtherFloor(st, t.fix.floor) ? 2 : 1);
  const tags = [...st.tags.values()].filter((t) => t.fix).sort((a, b) => rank(b) - rank(a));
  const labels = [];
  for (const tag of tags) {
    const fix = tag.fix;
    const dim = onOtherFloor(st, fix.floor);
    ctx.globalAlpha = dim ? 0.22 : 1;
    trail(f, tag.trail, pick, tag.colour, ctx.globalAlpha);
    const [u, v] = pick(fix);
    ellipse(f, u, v, covBlocks(fix.cov)?.[covKey], tag.alert ? ALERT_RED : tag.colour);
    tagMark(f, u, v, tag, st);
    ctx.globalAlpha = 1;
    const age = st.tagAge(tag); // the same age as the tag list and the alerts (app.js)
    const text =
      (withFloor ? `${tag.id} · ${st.floorLabel(fix.floor)}` : tag.id) + (age > 5 ? ` · ${st.ageText(age)}` : "");
    labels.push({ x: f.px(u), y: f.py(v), text, dim, alert: Boolean(tag.alert), rank: rank(tag), id: tag.id, age });
  }
  drawLabels(f, labels.reverse());
  return labels.map((l) => ({ tag: l.id, text: l.text, age: Number(l.age.toFixed(1)) }));
}

/** A data-* handle written only when its text changes. */
function record(canvas, key, value) {
  const text = JSON.stringify(value);
  if (canvas.dataset[key] !== text) canvas.dataset[key] = text;
}

function scaleBar(f) {
  const { ctx } = f;
  const len = niceStep(f.w / f.su, 6);
  const x = f.w - 16 - len * f.su,
    y = 18;
  ctx.strokeStyle = "#b9c3d3";
  ctx.lineWidth = 2;
  ctx.beginPath();
  ctx.moveTo(x, y - 4);
  ctx.lineTo(x, y);
  ctx.lineTo(x + len * f.su, y);
  ctx.lineTo(x + len * f.su, y - 4);
  ctx.stroke();
  ctx.fillStyle = "#b9c3d3";
  ctx.font = "10px system-ui, sans-serif";
  ctx.textAlign = "center";
  ctx.fillText(`${len} m`, x + (len * f.su) / 2, y - 6);
}

/** The selected floor's heights [bottom, top), or null with every floor shown. */
function floorRange(st) {
  if (st.floor === "all") return null;
  const floors = st.site.floors || [];
  const i = floors.findIndex((fl) => fl.index === st.floor);
  if (i < 0) return null;
  const top = i + 1 < floors.length ? floors[i + 1].z : Math.max(extent(st).max[2], floors[i].z);
  return [floors[i].z, top];
}

/** The site volume grown to hold every anchor (ladder anchors stand outside the building), 1 m margin. */
function extent(st) {
  const v = st.site.volume;
  const ok = v?.min?.length === 3 && v?.max?.length === 3 && [0, 1, 2].every((k) => v.max[k] > v.min[k]);
  const pts = [...st.anchors.values()];
  if (!ok) pts.push(...[...st.tags.values()].map((t) => t.fix).filter(Boolean));
  const lo = ok ? [...v.min] : [Infinity, Infinity, Infinity];
  const hi = ok ? [...v.max] : [-Infinity, -Infinity, -Infinity];
  for (const p of pts) {
    [p.x, p.y, p.z].forEach((c, k) => {
      if (!Number.isFinite(c)) return;
      if (c < lo[k]) lo[k] = c - 1;
      if (c > hi[k]) hi[k] = c + 1;
    });
  }
  if (!lo.every(Number.isFinite)) return { min: [0, 0, 0], max: [10, 10, 3], volume: null };
  for (let k = 0; k < 3; k++) if (hi[k] - lo[k] < 1) hi[k] = lo[k] + 1;
  return { min: lo, max: hi, volume: ok ? v : null };
}

/**
 * The plan's world box: the site extent, or with st.zoom = {k, cu, cv} a box k times smaller
 * centred on (cu, cv).
 */
function planBox(st) {
  const { min, max } = extent(st);
  const z = st.zoom;
  if (!z || z.k <= 1) return [min[0], min[1], max[0], max[1]];
  const hu = (max[0] - min[0]) / 2 / z.k,
    hv = (max[1] - min[1]) / 2 / z.k;
  return [z.cu - hu, z.cv - hv, z.cu + hu, z.cv + hv];
}

export function drawPlan(canvas, st) {
  const { volume: v } = extent(st);
  const f = new Frame(canvas, planBox(st), [40, 70, 30, 24]);
  f.ctx.clearRect(0, 0, f.w, f.h);
  f.clip();
  outline(f, v && [v.min[0], v.min[1], v.max[0], v.max[1]]);
  f.ctx.restore();
  grid(f);
  f.clip();
  record(canvas, "zones", drawZones(f, st.site.zones, floorRange(st)));
  recordLinks(canvas, drawLinks(f, st, (p) => [p.x, p.y]));
  drawAnchors(f, st, (p) => [p.x, p.y]);
  record(canvas, "labels", drawTags(f, st, (p) => [p.x, p.y], "xy", true));
  recordTrails(canvas, st);
  f.ctx.restore();
  scaleBar(f);
  st.planFrame = f;
  canvas.dataset.zoom = (st.zoom?.k ?? 1).toFixed(2);
  return f;
}

/**
 * Wheel zooms about the pointer, dragging pans, a double click shows the whole site again.
 * Works on st.zoom, which drawPlan reads.
 */
export function attachPlanZoom(canvas, st) {
  const world = (e) => {
    const f = st.planFrame;
    const r = canvas.getBoundingClientRect();
    return [(e.clientX - r.left - f.ox) / f.su, (f.oy - (e.clientY - r.top)) / f.sv];
  };
  const centre = () => {
    const [u0, v0, u1, v1] = planBox(st);
    return [(u0 + u1) / 2, (v0 + v1) / 2];
  };
  canvas.addEventListener(
    "wheel",
    (e) => {
      if (!st.planFrame) return;
      e.preventDefault();
      const k0 = st.zoom?.k ?? 1;
      const k = Math.min(Math.max(k0 * Math.exp(-e.deltaY * 0.0015), 1), 40);
      const [pu, pv] = world(e);
      const [cu, cv] = centre();
      const r = k0 / k; // the point under the pointer stays put
      st.zoom = k <= 1 ? null : { k, cu: pu + (cu - pu) * r, cv: pv + (cv - pv) * r };
    },
    { passive: false },
  );
  let drag = null;
  canvas.addEventListener("pointerdown", (e) => {
    if (st.zoom) drag = { x: e.clientX, y: e.clientY };
  });
  window.addEventListener("pointerup", () => (drag = null));
  canvas.addEventListener("pointermove", (e) => {
    if (!drag || !st.zoom || !st.planFrame) return;
    st.zoom.cu -= (e.clientX - drag.x) / st.planFrame.su;
    st.zoom.cv += (e.clientY - drag.y) / st.planFrame.sv;
    drag = { x: e.clientX, y: e.clientY };
  });
  canvas.addEventListener("dblclick", () => (st.zoom = null));
}

export function drawElevation(canvas, st) {
  const { min, max, volume: v } = extent(st);
  const k = st.elevAxis === "y" ? 1 : 0;
  // room on the right for the floor labels, which carry the configured names ("3 · mezzanine")
  const measure = canvas.getContext("2d");
  measure.font = "10px system-ui, sans-serif";
  const widest = Math.max(0, ...(st.site.floors || []).map((fl) => measure.measureText(st.floorText(fl.index)).width));
  const f = new Frame(canvas, [min[k], min[2], max[k], max[2]], [40, Math.max(60, Math.ceil(widest) + 12), 22, 22], 3);
  const { ctx } = f;
  ctx.clearRect(0, 0, f.w, f.h);
  outline(f, v && [v.min[k], v.min[2], v.max[k], v.max[2]]);
  grid(f);
  const floors = st.site.floors || [];
  const floorLabels = [];
  floors.forEach((fl, i) => {
    const top = i + 1 < floors.length ? floors[i + 1].z : max[2];
    if (fl.index === st.floor) {
      ctx.fillStyle = "rgba(90,150,255,0.16)";
      ctx.fillRect(f.px(min[k]), f.py(top), f.su * (max[k] - min[k]), f.sv * (top - fl.z));
    }
    ctx.strokeStyle = fl.index === st.floor ? "#7fb0ff" : "rgba(170,185,215,0.45)";
    ctx.lineWidth = fl.index === st.floor ? 2 : 1;
    ctx.beginPath();
    ctx.moveTo(f.px(min[k]), f.py(fl.z));
    ctx.lineTo(f.px(max[k]), f.py(fl.z));
    ctx.stroke();
    ctx.fillStyle = fl.index === st.floor ? "#a9c8ff" : "#8a96a8";
    ctx.font = "10px system-ui, sans-serif";
    ctx.textAlign = "left";
    const label = st.floorText(fl.index);
    ctx.fillText(label, f.px(max[k]) + 4, f.py(fl.z) - 2);
    floorLabels.push({ floor: fl.index, text: label });
  });
  record(canvas, "floors", floorLabels);
  const pick = k ? (p) => [p.y, p.z] : (p) => [p.x, p.z];
  recordLinks(canvas, drawLinks(f, st, pick));
  drawAnchors(f, st, pick);
  drawTags(f, st, pick, k ? "yz" : "xz", false);
  if (f.su > 1.05 * f.sv) {
    ctx.fillStyle = "#7d8899";
    ctx.font = "10px system-ui, sans-serif";
    ctx.textAlign = "right";
    ctx.fillText(`${k ? "y" : "x"} drawn ×${(f.su / f.sv).toFixed(1)}`, f.w - 10, 14);
  }
  return f;
}
