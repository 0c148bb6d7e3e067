// Preloaded into splat-transform (node --require) by tests/splat_transform.py: replaces
// Math.random with a fixed-seed generator (mulberry32, seed from ARAPGS_JS_SEED), so that its
// k-means (random initial centroids) gives the same SOG for the same seed and tests can compare
// against a stated sample of its encodings instead of one random draw.
let state = Number(process.env.ARAPGS_JS_SEED || 1) >>> 0;
Math.random = function seededRandom() {
  state = (state + 0x6d2b79f5) >>> 0;
  let t = state;
  t = Math.imul(t ^ (t >>> 15), t | 1);
  t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
  return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
};
