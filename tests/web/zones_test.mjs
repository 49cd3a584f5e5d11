// Checks of web/zones.js: which outline and heights the plan takes from a zone, and when it is dimmed.
//   node --test tests/web/zones_test.mjs
import assert from "node:assert/strict";
import test from "node:test";

import { zoneHeights, zoneMissesFloor, zoneOutline } from "../../web/zones.js";

test("a polygon zone is drawn as its polygon", () => {
  const poly = [
    [0, 0],
    [4, 0],
    [4, 4],
    [3, 4],
    [3, 1],
    [1, 1],
    [1, 4],
    [0, 4],
  ];
  assert.deepEqual(zoneOutline({ name: "u", polygon: poly, z: [0, 3] }), poly);
  assert.equal(zoneOutline({ name: "two", polygon: [[0, 0], [1, 1]] }), null);
  assert.equal(zoneOutline({ name: "bad", polygon: [[0, 0], [1, null], [0, 1]] }), null);
});

test("the box form of older servers is a rectangle over min[2]…max[2]", () => {
  const box = { name: "roof deck", min: [15, 15, 27], max: [45, 45, 30] };
  assert.deepEqual(zoneOutline(box), [
    [15, 15],
    [45, 15],
    [45, 45],
    [15, 45],
  ]);
  assert.deepEqual(zoneHeights(box), [27, 30]);
});

test("heights: null is unbounded, and a zone is dimmed only when it misses the floor", () => {
  const upstairs = { polygon: [[0, 0], [1, 0], [0, 1]], z: [2.7, null] };
  assert.deepEqual(zoneHeights(upstairs), [2.7, Infinity]);
  assert.equal(zoneMissesFloor(upstairs, [0, 3]), false); // 2.7 … ∞ reaches into 0 … 3
  assert.equal(zoneMissesFloor(upstairs, [-3, 0]), true);
  assert.equal(zoneMissesFloor(upstairs, null), false); // every floor shown
  const ground = { polygon: [[0, 0], [1, 0], [0, 1]], z: [null, 2.7] };
  assert.equal(zoneMissesFloor(ground, [2.7, 5.7]), true); // touching at the top edge only
  assert.equal(zoneMissesFloor(ground, [0, 3]), false);
});
