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
