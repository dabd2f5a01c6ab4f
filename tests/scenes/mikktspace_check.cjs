// Compares Relief's tangents (relief scene S --corners OUT.json) with the reference MikkTSpace implementation (npm
// `mikktspace`, a WebAssembly build of the reference C code) corner by corner.
// Usage: node mikktspace_check.cjs MIKKTSPACE_DIR CORNERS.json [--max-deg D] [--smooth NAME,NAME]
// Prints, per mesh whose tangents Relief generated: the angle between the two tangents (mean, p99, max, in degrees)
// and the corners whose handedness (w) differs. Exits 1 when any handedness differs, or when a mesh named by --smooth
// has a tangent more than D degrees (default 0.5) from the reference.
const fs = require('fs');
const path = require('path');
const args = process.argv.slice(2);
const mikk = require(path.resolve(args[0], 'dist/main/mikktspace_main.js'));
const meshes = JSON.parse(fs.readFileSync(args[1], 'utf8'));
let maxDeg = 0.5, smooth = [];
for (let i = 2; i < args.length; ++i) {
  if (args[i] === '--max-deg') maxDeg = Number(args[++i]);
  else if (args[i] === '--smooth') smooth = args[++i].split(',');
}
let failed = false, checked = 0;
for (const m of meshes) {
  if (!m.generated) continue;
  // Relief's uv is already (u, 1 - v_glTF): the reference computes in the same uv, so its tangents and signs are
  // compared as they are (three.js's computeMikkTSpaceTangents negates w instead, running on glTF's own v).
  const ref = mikk.generateTangents(new Float32Array(m.position), new Float32Array(m.normal), new Float32Array(m.uv));
  const n = m.position.length / 3;
  const angles = [];
  let flips = 0;
  for (let c = 0; c < n; ++c) {
    const a = m.tangent.slice(4 * c, 4 * c + 3), b = [ref[4 * c], ref[4 * c + 1], ref[4 * c + 2]];
    const la = Math.hypot(...a), lb = Math.hypot(...b);
    const dot = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (la * lb);
    angles.push(Math.acos(Math.max(-1, Math.min(1, dot))) * 180 / Math.PI);
    if ((m.tangent[4 * c + 3] < 0) !== (ref[4 * c + 3] < 0)) ++flips;
  }
  angles.sort((x, y) => x - y);
  const mean = angles.reduce((s, x) => s + x, 0) / n;
  const p99 = angles[Math.min(n - 1, Math.floor(0.99 * n))], max = angles[n - 1];
  const isSmooth = smooth.some((s) => m.name.includes('"' + s + '"'));
  const bad = flips > 0 || (isSmooth && max > maxDeg);
  failed = failed || bad;
  ++checked;
  console.log(`${m.name}: ${n} corners, angle to MikkTSpace mean ${mean.toFixed(4)} p99 ${p99.toFixed(4)} max ${max.toFixed(4)} deg, ` +
              `handedness differs at ${flips}${isSmooth ? ` (smooth: max must be <= ${maxDeg})` : ''}${bad ? '  FAIL' : ''}`);
}
if (!checked) {
  console.log('no mesh with generated tangents');
  process.exit(1);
}
process.exit(failed ? 1 : 0);
