// The exported glTF as avatar tools read it: the Khronos glTF validator (0 errors, 0
// warnings), then three.js's GLTFLoader (morph target names, the muscles' ranges in the
// mesh's extras, normals, the material), and poses built the way three.js blends morph
// targets compared with `myoface deform`'s exact mesh (OBJ) for the same contractions.
//   node gltf_test.mjs MYOFACE RIG_JSON WORK_DIR
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import assert from 'node:assert/strict';
import validator from 'gltf-validator';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

const [myoface, rigJson, work] = process.argv.slice(2);
mkdirSync(work, { recursive: true });
const glb = join(work, 'face.glb');
execFileSync(myoface, ['export-gltf', '-o', glb], { stdio: 'inherit' });
const bytes = new Uint8Array(readFileSync(glb));

// 1. Khronos validator.
const report = await validator.validateBytes(bytes);
const issues = report.issues;
console.log(`gltf-validator ${report.validatorVersion}: ${issues.numErrors} errors, ` +
            `${issues.numWarnings} warnings, ${issues.numInfos} infos, ${issues.numHints} hints`);
for (const m of issues.messages) {
  console.log(`  ${m.severity} ${m.code} ${m.pointer ?? ''}: ${m.message}`);
}
assert.equal(issues.numErrors, 0, 'validator errors');
assert.equal(issues.numWarnings, 0, 'validator warnings');

// 2. three.js.
const gltf = await new Promise((resolve, reject) =>
  new GLTFLoader().parse(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength),
                         '', resolve, reject));
let mesh = null;
gltf.scene.traverse((o) => { if (o.isMesh) mesh = o; });
assert.ok(mesh, 'a mesh');
const rig = JSON.parse(readFileSync(rigJson, 'utf8'));
const dict = mesh.morphTargetDictionary;
const info = mesh.userData.myoface;
assert.ok(info, 'mesh extras.myoface as userData');
assert.equal(info.muscles.length, rig.muscles.length);
rig.muscles.forEach((m, i) => {
  const e = info.muscles[i];
  assert.equal(e.name, m.name);
  assert.deepEqual(e.range, m.range, `${m.name} range`);
  const far = Math.abs(m.range[0]) > Math.abs(m.range[1]) ? m.range[0] : m.range[1];
  assert.equal(e.far, far, `${m.name} far bound`);
  assert.equal(dict[m.name], e.targets[0], `${m.name}: targetNames names its first target`);
  e.targets.slice(1).forEach((k, p) => assert.equal(dict[`${m.name}.t${p + 2}`], k));
  assert.equal(e.targets.length > 1, m.kind === 'rotation', `${m.name}: powers only for rotations`);
});
const geo = mesh.geometry;
const pos = geo.attributes.position, nrm = geo.attributes.normal;
assert.ok(nrm, 'vertex normals (no flat-shading fallback)');
assert.equal(nrm.count, pos.count);
for (let v = 0; v < nrm.count; ++v) {
  const len = Math.hypot(nrm.getX(v), nrm.getY(v), nrm.getZ(v));
  assert.ok(Math.abs(len - 1) < 1e-4, `unit normal ${v}`);
}
assert.equal(geo.morphAttributes.position.length, Object.keys(dict).length);
assert.equal(geo.morphAttributes.normal.length, Object.keys(dict).length);
assert.ok(geo.morphTargetsRelative, 'glTF targets are relative');
assert.ok(mesh.material.isMeshStandardMaterial, 'PBR metallic-roughness material');
assert.equal(mesh.material.flatShading, false);
assert.equal(mesh.material.metalness, 0);

// 3. Poses: the weights from the file's rule, blended as three.js does
// (position + sum w_k target_k), against `myoface deform`.
function blend(contractions) {
  const w = new Float64Array(Object.keys(dict).length);
  for (const [name, c] of Object.entries(contractions)) {
    const e = info.muscles.find((m) => m.name === name);
    e.targets.forEach((k, p) => { w[k] = Math.pow(c / e.far, p + 1); });
  }
  const out = new Float64Array(pos.count * 3);
  for (let v = 0; v < pos.count; ++v) {
    for (let a = 0; a < 3; ++a) {
      let x = pos.getComponent(v, a);
      w.forEach((wk, k) => {
        if (wk !== 0) x += wk * geo.morphAttributes.position[k].getComponent(v, a);
      });
      out[3 * v + a] = x;
    }
  }
  return out;
}
function deform(contractions) {
  const obj = join(work, 'pose.obj');
  const arg = Object.entries(contractions).map(([n, c]) => `${n}=${c}`).join(',');
  execFileSync(myoface, ['deform', '--contractions', arg, '-o', obj], { stdio: 'ignore' });
  return readFileSync(obj, 'utf8').split('\n').filter((l) => l.startsWith('v '))
    .flatMap((l) => l.trim().split(/\s+/).slice(1).map(Number));
}
const poses = [{ jaw: 0.5 }, { jaw: 0.25 }, { blink_L: 0.5 }, { blink_L: -0.3 },
               { lid_tightener_R: 0.5 }, { zygomatic_major_L: 5 }];
for (const p of poses) {
  const got = blend(p), want = deform(p);
  assert.equal(want.length, got.length);
  let worst = 0;
  for (let v = 0; v < pos.count; ++v) {
    worst = Math.max(worst, Math.hypot(got[3 * v] - want[3 * v], got[3 * v + 1] - want[3 * v + 1],
                                       got[3 * v + 2] - want[3 * v + 2]));
  }
  console.log(`${JSON.stringify(p)}: three.js blend vs myoface deform, max ${worst.toFixed(4)} mm`);
  assert.ok(worst < 0.1, `${JSON.stringify(p)} within 0.1 mm`);
}
console.log('ok');
