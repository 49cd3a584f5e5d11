// The site's zones on the plan (docs/web.md): each polygon as a dashed outline with its name, dimmed
// when its heights miss the selected floor's. Zones come from /api/site or /api/zones as
// {name, polygon: [[x, y], ...], z: [bottom, top]} (null = unbounded); the {name, min, max} boxes of
// older servers are drawn as rectangles.

/** The outline [[x, y], ...] of a zone, or null when it has none (fewer than 3 vertices). */
export function zoneOutline(z) {
  const pts = Array.isArray(z?.polygon)
    ? z.polygon
    : z?.min && z?.max
      ? [
          [z.min[0], z.min[1]],
          [z.max[0], z.min[1]],
          [z.max[0], z.max[1]],
          [z.min[0], z.max[1]],
        ]
      : null;
  if (!pts || pts.length < 3 || !pts.every((p) => Number.isFinite(p?.[0]) && Number.isFinite(p?.[1]))) return null;
  return pts;
}

/** The zone's heights [bottom, top]: ±Infinity where unbounded. */
export function zoneHeights(z) {
  const [lo, hi] = Array.isArray(z?.z) && z.z.length === 2 ? z.z : [z?.min?.[2], z?.max?.[2]];
  return [Number.isFinite(lo) ? lo : -Infinity, Number.isFinite(hi) ? hi : Infinity];
}

/** Whether the zone's heights miss a floor's [bottom, top) (null: every floor shown, nothing misses). */
export function zoneMissesFloor(z, range) {
  if (!range) return false;
  const [lo, hi] = zoneHeights(z);
  return hi <= range[0] || lo >= range[1];
}

/**
 * Draws the zones on the plan frame `f`; returns what was drawn ({name, dim, px: the outline in
 * canvas px}) for the plan's data-zones.
 */
export function drawZones(f, list, range) {
  const { ctx } = f;
  const drawn = [];
  for (const z of list || []) {
    const pts = zoneOutline(z);
    if (!pts) continue;
    const dim = zoneMissesFloor(z, range);
    ctx.globalAlpha = dim ? 0.3 : 1;
    ctx.beginPath();
    pts.forEach(([x, y], i) => (i ? ctx.lineTo(f.px(x), f.py(y)) : ctx.moveTo(f.px(x), f.py(y))));
    ctx.closePath();
    ctx.setLineDash([4, 4]);
    ctx.strokeStyle = "rgba(150,170,210,0.5)";
    ctx.stroke();
    ctx.setLineDash([]);
    if (z.name) {
      ctx.fillStyle = "rgba(170,185,215,0.7)";
      ctx.font = "11px system-ui, sans-serif";
      ctx.textAlign = "left";
      ctx.fillText(z.name, f.px(pts[0][0]) + 4, f.py(pts[0][1]) - 4);
    }
    ctx.globalAlpha = 1;
    const px = pts.map(([x, y]) => [Math.round(f.px(x)), Math.round(f.py(y))]);
    drawn.push({ name: String(z.name ?? ""), dim, px });
  }
  return drawn;
}
