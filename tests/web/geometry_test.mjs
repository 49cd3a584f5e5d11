// Checks of web/geometry.js (the 95 % ellipse the view draws) against closed forms.
//   node --test tests/web/geometry_test.mjs
import assert from "node:assert/strict";
import test from "node:test";

import { covBlocks, ellipse95, K95_2D, niceAtLeast, niceStep, trailJoins } from "../../web/geometry.js";

const near = (a, b, tol = 1e-12) => assert.ok(Math.abs(a - b) <= tol, `${a} != ${b}`);

test("K95 is the square root of the chi-square(2) 95 % quantile", () => {
  near(K95_2D, 2.447746830680816, 1e-12); // chi2inv(0.95, 2) = 5.991464547107979
  near(K95_2D ** 2, 5.991464547107979, 1e-12);
});

test("axis-aligned covariance: semi-axes K·σ along the axes", () => {
  const e = ellipse95(4, 0, 1);
  near(e.major, 2 * K95_2D);
  near(e.minor, K95_2D);
  near(e.angle, 0);
  near(ellipse95(1, 0, 4).angle, Math.PI / 2);
});

test("rotated covariance R·diag(4, 1)·Rᵀ gives back the rotation", () => {
  for (const th of [0.3, Math.PI / 4, 1.2, -0.7]) {
    const c = Math.cos(th),
      s = Math.sin(th);
    const a = 4 * c * c + s * s,
      b = 3 * c * s,
      d = 4 * s * s + c * c;
    const e = ellipse95(a, b, d);
    near(e.major, 2 * K95_2D, 1e-12);
    near(e.minor, K95_2D, 1e-12);
    near(Math.tan(e.angle), Math.tan(th), 1e-9);
  }
});

test("the docs/server.md example: radius 0.11 m is the major semi-axis", () => {
  const { xy } = covBlocks([0.0021, 0.0001, 0.0, 0.0019, 0.0, 0.0042]);
  const e = ellipse95(...xy);
  near(e.major, K95_2D * Math.sqrt(0.002 + Math.SQRT2 * 1e-4), 1e-12);
  assert.equal(e.major.toFixed(2), "0.11");
});

test("singular and slightly indefinite blocks do not give NaN", () => {
  const e = ellipse95(1, 1, 1);
  near(e.minor, 0, 1e-7);
  near(e.major, K95_2D * Math.SQRT2, 1e-12);
  assert.ok(Number.isFinite(ellipse95(1e-6, 2e-6, 1e-6).minor));
});

test("covBlocks: xy, xz, yz blocks; null for a missing or non-finite covariance", () => {
  const b = covBlocks([1, 2, 3, 4, 5, 6]);
  assert.deepEqual(b, { xy: [1, 2, 4], xz: [1, 3, 6], yz: [4, 5, 6] });
  assert.equal(covBlocks(undefined), null);
  assert.equal(covBlocks([1, 2, 3]), null);
  assert.equal(covBlocks([1, null, 0, 1, 0, 1]), null); // the server writes non-finite numbers as null
});

test("niceStep picks 1-2-5 steps", () => {
  assert.equal(niceStep(2, 10), 0.2);
  assert.equal(niceStep(30, 10), 2);
  assert.equal(niceStep(40, 10), 5);
  assert.equal(niceStep(100, 10), 10);
  assert.equal(niceStep(0), 1);
});

test("niceAtLeast: the smallest 1-2-5 step not below x", () => {
  assert.equal(niceAtLeast(3.6), 5);
  assert.equal(niceAtLeast(5), 5);
  assert.equal(niceAtLeast(0.13), 0.2);
  assert.equal(niceAtLeast(6), 10);
  assert.equal(niceAtLeast(1), 1);
  assert.equal(niceAtLeast(-1), 1);
});

test("trails join walking and stair climbing, not jumps, gaps or floors skipped", () => {
  const p = { t: 100, x: 20, y: 20, z: 9 };
  const at = (dt, dx, dy, dz) => ({ t: p.t + dt, x: p.x + dx, y: p.y + dy, z: p.z + dz });
  assert.ok(trailJoins(p, at(0.2, 0.3, 0, 0.12)), "walking up the stairs at 5 Hz");
  assert.ok(trailJoins(p, at(0.2, 2.2, 0, 1.2)), "a noisy fix (2.2 m, 1.2 m in z)");
  assert.ok(trailJoins(p, at(4, 6, 0, 3)), "a floor climbed over a few seconds without fixes");
  assert.ok(!trailJoins(p, at(0.2, 0, 0, -8.1)), "the demo's loop: floors down in one fix");
  assert.ok(!trailJoins(p, at(0.2, -5, 4, 0)), "the demo's loop: 6 m across in one fix");
  assert.ok(!trailJoins(p, at(0.2, 0, 0, 3)), "a floor up without the heights between");
  assert.ok(!trailJoins(p, at(30, 1, 0, 0)), "30 s without a fix (the demo's lost tag)");
  assert.ok(!trailJoins(p, at(-1, 5, 0, 0)), "time running back with a jump");
});
