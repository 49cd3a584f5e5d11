// Pure geometry for the views: the 95 % confidence ellipse of a 2x2 covariance block and the
// grid spacing of a plot. No DOM here, so it can be checked in node.

/** sqrt of the chi-square(2 dof) 95 % quantile: the same 2.4477 the server uses for "radius". */
export const K95_2D = Math.sqrt(-2 * Math.log(0.05));

/**
 * The 95 % ellipse of a symmetric 2x2 covariance [[a, b], [b, c]] (m^2).
 * Returns semi-axes (m, major >= minor) and the major axis angle (rad, from the first axis).
 */
export function ellipse95(a, b, c) {
  const mean = (a + c) / 2;
  const diff = (a - c) / 2;
  const r = Math.hypot(diff, b);
  const l1 = Math.max(mean + r, 0);
  const l2 = Math.max(mean - r, 0);
  return {
    major: K95_2D * Math.sqrt(l1),
    minor: K95_2D * Math.sqrt(l2),
    angle: 0.5 * Math.atan2(2 * b, a - c),
  };
}

/** The xy and xz blocks of the fix JSON's cov = [xx, xy, xz, yy, yz, zz]; null when absent. */
export function covBlocks(cov) {
  if (!Array.isArray(cov) || cov.length !== 6 || !cov.every(Number.isFinite)) return null;
  const [xx, xy, xz, yy, yz, zz] = cov;
  return { xy: [xx, xy, yy], xz: [xx, xz, zz], yz: [yy, yz, zz] };
}

/** A 1-2-5 step giving about `target` intervals over `span`. */
export function niceStep(span, target = 8) {
  if (!(span > 0)) return 1;
  const raw = span / target;
  const p = 10 ** Math.floor(Math.log10(raw));
  const m = raw / p;
  return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}

/** The smallest 1-2-5 step that is at least `x` (> 0). */
export function niceAtLeast(x) {
  if (!(x > 0)) return 1;
  const p = 10 ** Math.floor(Math.log10(x));
  for (const m of [1, 2, 5, 10]) if (m * p >= x * (1 - 1e-12)) return m * p;
  return 10 * p;
}

/**
 * Limits for joining two consecutive trail points (site clock s, metres). A trail is broken where
 * a straight line between two fixes would claim a path nobody walked: the demo's loop (every
 * firefighter jumps back to the stairwell), a tag that was silent, a fix that lands floors away.
 * Each test has a noise allowance so that fix scatter (decimetres, the odd 2 m outlier of a 5 Hz
 * track) never breaks a walking or climbing trail; the speeds are well above a firefighter's (about
 * 1.5 m/s walking, 0.6 m/s up the stairs) and well below a jump to the start (tens of m/s).
 */
export const TRAIL_JOIN = {
  maxGap: 5, // s without a fix: we do not know the path in between (a lost tag is lost after 10 s)
  speed: 8, // m/s horizontally, a sprint
  noise: 2.5, // m allowed on top (two fixes' scatter)
  climb: 2, // m/s vertically: stairs and ladders; a floor (3 m) in under a second is a jump
  noiseZ: 1.5, // m allowed on top (z scatters more than x-y)
};

/**
 * Whether a trail may be drawn as a straight line from point p to the next point q ({t, x, y, z}).
 * Time runs backwards or stalls (a repeated fix) only with dt <= 0: treated as not joinable when
 * the points are apart.
 */
export function trailJoins(p, q, lim = TRAIL_JOIN) {
  const dt = q.t - p.t;
  if (!(dt <= lim.maxGap)) return false;
  const d = Math.hypot(q.x - p.x, q.y - p.y);
  const dz = Math.abs(q.z - p.z);
  const t = Math.max(dt, 0);
  return d <= lim.speed * t + lim.noise && dz <= lim.climb * t + lim.noiseZ;
}
