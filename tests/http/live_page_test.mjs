// End-to-end test of the live page: starts `myoface run --http` on a clip, opens the page
// in Debian's headless Chromium (playwright-core drives it), and checks from the browser
// that the image updates, the 3D canvas is drawn and changes with the face, the numbers
// update, and "Calibrate neutral now" changes the neutral in use. Saves a screenshot.
//   node live_page_test.mjs MYOFACE CLIP OUT_DIR
// Exit 0 pass, 1 fail, 77 skip (no Chromium).
import { spawn } from "node:child_process";
import { existsSync, mkdirSync } from "node:fs";
import { chromium } from "playwright-core";

const [myoface, clip, outDir] = process.argv.slice(2);
const CHROMIUM = process.env.MYOFACE_CHROMIUM || "/usr/bin/chromium";
if (!existsSync(CHROMIUM)) {
  console.log(`SKIP: no Chromium at ${CHROMIUM} (apt-get install chromium)`);
  process.exit(77);
}
mkdirSync(outDir, { recursive: true });

let failures = 0;
function check(ok, what) {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures++;
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// --- the run -------------------------------------------------------------------------
const run = spawn(myoface, ["run", "--input", clip, "--realtime", "--http", "127.0.0.1:0",
                            "--http-calibrate-frames", "10"], { stdio: ["ignore", "pipe", "pipe"] });
let log = "";
const url = await new Promise((resolve, reject) => {
  const timer = setTimeout(() => reject(new Error("no page address within 60 s:\n" + log)), 60000);
  const onData = (d) => {
    log += d.toString();
    const m = log.match(/live page: (http:\/\/\S+)/);
    if (m) { clearTimeout(timer); resolve(m[1]); }
  };
  run.stdout.on("data", onData);
  run.stderr.on("data", onData);
  run.on("exit", (code) => reject(new Error(`myoface exited (${code}) before serving:\n${log}`)));
});
console.log("page:", url);

const browser = await chromium.launch({
  executablePath: CHROMIUM,
  args: ["--headless=new", "--no-sandbox", "--disable-gpu", "--use-angle=swiftshader",
         "--enable-unsafe-swiftshader", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 700 } });
  const errors = [];
  page.on("pageerror", (e) => errors.push(String(e)));

  // The page without its token is refused.
  const bare = await page.goto(url.replace(/\?token=.*/, ""));
  check(bare.status() === 403, `the page without the token is refused (${bare.status()})`);

  await page.goto(url);
  await page.waitForSelector("body[data-connected='1']", { timeout: 20000 });
  check(true, "the WebSocket connected");

  // Frames and images arrive, and keep arriving.
  await page.waitForFunction(() => Number(document.body.dataset.images || 0) >= 3, null, { timeout: 20000 });
  const f1 = await page.evaluate(() => Number(document.body.dataset.frame));
  const img1 = await page.evaluate(() => Number(document.body.dataset.images));
  await sleep(1500);
  const f2 = await page.evaluate(() => Number(document.body.dataset.frame));
  const img2 = await page.evaluate(() => Number(document.body.dataset.images));
  check(f2 > f1, `the frame number updates (${f1} -> ${f2})`);
  check(img2 > img1, `the image updates (${img1} -> ${img2} JPEGs)`);
  const fps = await page.textContent("#fps");
  check(Number(fps) > 0, `fps is shown (${fps})`);
  const face = await page.textContent("#face-state");
  check(face === "tracked" || face === "detected", `the face is found (${face})`);

  // The 3D canvas: drawn (not one flat colour) and changing as the clip's face changes.
  const grab = () => page.evaluate(() => {
    const src = document.getElementById("face");
    const c = document.createElement("canvas");
    c.width = 96; c.height = 96;
    const ctx = c.getContext("2d");
    ctx.drawImage(src, 0, 0, 96, 96);
    return Array.from(ctx.getImageData(0, 0, 96, 96).data);
  });
  const a = await grab();
  const distinct = new Set();
  for (let i = 0; i < a.length; i += 4) distinct.add((a[i] << 16) | (a[i + 1] << 8) | a[i + 2]);
  check(distinct.size > 50, `the 3D canvas is drawn (${distinct.size} distinct colours)`);
  let maxDiff = 0;
  for (let k = 0; k < 10 && maxDiff < 0.5; k++) {
    await sleep(1000);
    const b = await grab();
    let sum = 0;
    for (let i = 0; i < a.length; i++) sum += Math.abs(a[i] - b[i]);
    maxDiff = Math.max(maxDiff, sum / a.length);
  }
  check(maxDiff >= 0.5, `the 3D canvas changes with the face (mean |diff| ${maxDiff.toFixed(2)} / 255)`);

  // Calibrate now: the neutral in use becomes "calibrated".
  const before = await page.evaluate(() => document.body.dataset.neutral);
  await page.click("#calibrate");
  let after = before;
  try {
    await page.waitForFunction(() => document.body.dataset.neutral === "calibrated", null, { timeout: 20000 });
    after = "calibrated";
  } catch (e) {
    after = await page.evaluate(() => document.body.dataset.neutral);
  }
  check(before !== "calibrated" && after === "calibrated",
        `"Calibrate neutral now" changes the neutral (${before} -> ${after})`);

  await page.screenshot({ path: `${outDir}/live-page.png` });
  console.log(`screenshot: ${outDir}/live-page.png`);
  check(errors.length === 0, `no script errors on the page${errors.length ? ": " + errors.join("; ") : ""}`);
} finally {
  await browser.close();
  run.kill("SIGTERM");
}
const code = await new Promise((r) => run.on("exit", (c, sig) => r(c ?? sig)));
console.log(`myoface run ended: ${code}`);
console.log(failures ? `${failures} checks failed` : "all checks passed");
process.exit(failures ? 1 : 0);
