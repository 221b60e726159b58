// The live page of `myoface run --http`: the camera image with the tracked landmarks,
// the face rig posed by the solved contractions, and the numbers of the run.
// One WebSocket carries everything (see docs/live-page.md):
//   text   {"type":"state", ...}  per frame at the page rate (numbers, landmarks, pose)
//   binary 'M' mesh, once per connection: u32 vertex count, u32 triangle count,
//          f32 xyz[V*3] (neutral), u32 indices[T*3]
//   binary 'V' vertices: u32 frame, f32 xyz[V*3] (deformed, model frame, pose-free)
//   binary 'J' JPEG: u32 frame, the frame as JPEG bytes
// Controls go back as text: {"cmd":"calibrate"} | {"cmd":"reset"}.
import * as THREE from "three";

const params = new URLSearchParams(window.location.search);
const token = params.get("token") || "";

const $ = (id) => document.getElementById(id);
const video = $("video");
const vctx = video.getContext("2d");
let lastState = null;
let lastImage = null;  // ImageBitmap of the latest JPEG

// ---- 3D face -------------------------------------------------------------------------
const faceCanvas = $("face");
const renderer = new THREE.WebGLRenderer({ canvas: faceCanvas, antialias: true,
                                           preserveDrawingBuffer: true });
renderer.setPixelRatio(1);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x20242b);
const camera = new THREE.PerspectiveCamera(30, 1, 1, 5000);
scene.add(new THREE.HemisphereLight(0xffffff, 0x404050, 1.2));
const key = new THREE.DirectionalLight(0xffffff, 1.6);
key.position.set(0.4, 0.6, 1);
scene.add(key);
const head = new THREE.Group();  // posed by the head rotation
scene.add(head);
let mesh = null;
let positions = null;  // Float32Array of the geometry's position attribute

function buildMesh(view) {
  const nv = view.getUint32(1, true);
  const nt = view.getUint32(5, true);
  const xyz = new Float32Array(view.buffer.slice(view.byteOffset + 9, view.byteOffset + 9 + nv * 12));
  const idx = new Uint32Array(view.buffer.slice(view.byteOffset + 9 + nv * 12,
                                                view.byteOffset + 9 + nv * 12 + nt * 12));
  const geometry = new THREE.BufferGeometry();
  positions = xyz;
  geometry.setAttribute("position", new THREE.BufferAttribute(positions, 3));
  geometry.setIndex(new THREE.BufferAttribute(idx, 1));
  geometry.computeVertexNormals();
  geometry.computeBoundingSphere();
  if (mesh) head.remove(mesh);
  mesh = new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({
    color: 0xd9b8a0, roughness: 0.75, metalness: 0.0, side: THREE.DoubleSide }));
  const s = geometry.boundingSphere;
  mesh.position.set(-s.center.x, -s.center.y, -s.center.z);
  head.add(mesh);
  camera.position.set(0, 0, s.radius * 4.2);
  camera.near = s.radius * 0.5;
  camera.far = s.radius * 10;
  camera.lookAt(0, 0, 0);
  camera.updateProjectionMatrix();
}

function updateVertices(view) {
  if (!mesh) return;
  const n = (view.byteLength - 5) / 4;
  if (n !== positions.length) return;
  const src = new Float32Array(view.buffer.slice(view.byteOffset + 5, view.byteOffset + view.byteLength));
  positions.set(src);
  mesh.geometry.attributes.position.needsUpdate = true;
  mesh.geometry.computeVertexNormals();
}

function resize3d() {
  const w = faceCanvas.clientWidth, h = faceCanvas.clientHeight;
  if (faceCanvas.width !== w || faceCanvas.height !== h) {
    renderer.setSize(w, h, false);
    camera.aspect = w / Math.max(1, h);
    camera.updateProjectionMatrix();
  }
}

// ---- image + landmarks ----------------------------------------------------------------
function drawVideo() {
  const st = lastState;
  if (lastImage) {
    if (video.width !== lastImage.width || video.height !== lastImage.height) {
      video.width = lastImage.width;
      video.height = lastImage.height;
    }
    vctx.drawImage(lastImage, 0, 0);
  }
  if (!st || !st.lm) return;
  const r = Math.max(1.5, video.width / 320);
  vctx.fillStyle = st.tracked ? "#3fe07a" : "#ffcc33";
  for (let k = 0; k + 1 < st.lm.length; k += 2) {
    vctx.beginPath();
    vctx.arc(st.lm[k], st.lm[k + 1], r, 0, 2 * Math.PI);
    vctx.fill();
  }
  vctx.strokeStyle = "#ff4d6d";
  vctx.lineWidth = Math.max(1, r * 0.8);
  for (const p of st.pupils || []) {
    vctx.beginPath();
    vctx.arc(p[0], p[1], r * 2.2, 0, 2 * Math.PI);
    vctx.stroke();
  }
}

// ---- numbers --------------------------------------------------------------------------
function fmt(v, d) { return (typeof v === "number" && isFinite(v)) ? v.toFixed(d) : "–"; }

function showState(st) {
  $("fps").textContent = fmt(st.fps, 1);
  $("latency").textContent = fmt(st.latency_ms, 1) + " ms";
  $("frame").textContent = String(st.frame);
  $("face-state").textContent = !st.face ? "no face" : (st.tracked ? "tracked" : "detected");
  $("top").textContent = st.top + " " + fmt(st.top_conf, 2);
  $("neutral").textContent = st.neutral + (st.neutral === "automatic" ? " (" + fmt(st.neutral_conf, 2) + ")" : "")
      + (st.calibrating ? ", calibrating " + st.calibrating : "");
  $("pose").textContent = "yaw " + fmt(st.pose[0], 1) + "°, pitch " + fmt(st.pose[1], 1) + "°, roll " + fmt(st.pose[2], 1) + "°";
  const list = $("muscles");
  list.textContent = "";
  for (const [name, value, hi] of st.muscles) {
    const row = document.createElement("div");
    row.className = "muscle";
    const label = document.createElement("span");
    label.textContent = name + " " + fmt(value, 2);
    const bar = document.createElement("i");
    bar.style.width = Math.max(0, Math.min(100, 100 * Math.abs(value) / Math.max(1e-6, hi))) + "%";
    row.append(label, bar);
    list.append(row);
  }
  const d2r = Math.PI / 180;
  head.rotation.set(st.pose[1] * d2r, st.pose[0] * d2r, st.pose[2] * d2r, "YXZ");
  document.body.dataset.frame = String(st.frame);
  document.body.dataset.neutral = st.neutral;
}

// ---- connection -----------------------------------------------------------------------
let socket = null;
function connect() {
  const proto = window.location.protocol === "https:" ? "wss:" : "ws:";
  socket = new WebSocket(proto + "//" + window.location.host + "/ws?token=" + encodeURIComponent(token),
                         "myoface-live");
  socket.binaryType = "arraybuffer";
  socket.onopen = () => { $("conn").textContent = "connected"; document.body.dataset.connected = "1"; };
  socket.onclose = () => {
    $("conn").textContent = "disconnected, retrying";
    document.body.dataset.connected = "0";
    setTimeout(connect, 1000);
  };
  socket.onmessage = async (ev) => {
    if (typeof ev.data === "string") {
      const msg = JSON.parse(ev.data);
      if (msg.type === "state") { lastState = msg; showState(msg); }
      else if (msg.type === "ack") $("last-cmd").textContent = msg.cmd + ": " + msg.result;
      return;
    }
    const view = new DataView(ev.data);
    const tag = String.fromCharCode(view.getUint8(0));
    if (tag === "M") buildMesh(view);
    else if (tag === "V") updateVertices(view);
    else if (tag === "J") {
      const blob = new Blob([new Uint8Array(ev.data, 5)], { type: "image/jpeg" });
      try {
        const bitmap = await createImageBitmap(blob);
        if (lastImage) lastImage.close();
        lastImage = bitmap;
        document.body.dataset.images = String(Number(document.body.dataset.images || 0) + 1);
      } catch (e) { /* a damaged JPEG: keep the last image */ }
    }
  };
}

function send(cmd) {
  if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify({ cmd }));
}
$("calibrate").onclick = () => send("calibrate");
$("reset").onclick = () => send("reset");

function frame() {
  resize3d();
  drawVideo();
  renderer.render(scene, camera);
  requestAnimationFrame(frame);
}
connect();
requestAnimationFrame(frame);
