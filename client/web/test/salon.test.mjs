// The salon page in a real browser (Debian's chromium, headless, driven by
// playwright-core): it loads, frames arrive and change, a press with water
// wets the hair near where the brush hit, the weather and the dryer reach
// the session, Shift+drag turns the head, a "before" copy is kept, and a
// gone session shows a readable message. Checks the session through the
// gateway's plain Connect JSON protocol, the way curl would. Given RESTART
// (a command that crashes hairsimd and starts it again on its state), the
// page reconnects to the same, still wet, session.
//
//   node salon.test.mjs GATEWAY_URL OUT_DIR [RESTART]
import { execFileSync } from "node:child_process";
import { readFileSync } from "node:fs";
import { chromium } from "playwright-core";

const [base, out, restart] = process.argv.slice(2);
if (!base || !out) throw new Error("usage: salon.test.mjs GATEWAY_URL OUT_DIR [RESTART]");
setTimeout(() => { console.error("salon test: over 240 s"); process.exit(1); }, 240_000).unref();

let failures = 0;
const check = (ok, what) => {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures++;
};
const until = async (what, fn, ms = 30_000) => {
  const end = Date.now() + ms;
  for (;;) {
    const v = await fn();
    if (v) return v;
    if (Date.now() > end) throw new Error(`salon test: timed out waiting for ${what}`);
    await new Promise((r) => setTimeout(r, 200));
  }
};
// A Connect unary call in JSON: no generated client.
const call = async (method, body, sessionId) => {
  const r = await fetch(`${base}hairsim.v1.HairSimulation/${method}`, {
    method: "POST",
    headers: { "content-type": "application/json", ...(sessionId ? { "x-session-id": sessionId } : {}) },
    body: JSON.stringify(body),
  });
  const json = await r.json();
  if (!r.ok) throw new Error(`${method}: HTTP ${r.status} ${JSON.stringify(json)}`);
  return json;
};
async function nodeStates(name) {
  const all = { local: [], global: [], wetness: [], perWisp: 0 };
  for (let start = 0; start !== -1;) {
    const r = await call("GetNodeStates", { name, wispStart: start }, name.split("/")[1]);
    all.local.push(...r.localPositions);
    all.global.push(...r.globalPositions);
    all.wetness.push(...(r.wetness ?? []));
    all.perWisp = r.nodesPerWisp;
    start = r.nextWispStart ?? 0;
  }
  return all;
}
const dist = (p, a, i) => Math.hypot(a[3 * i] - p.x, a[3 * i + 1] - p.y, a[3 * i + 2] - p.z);

const browser = await chromium.launch({ executablePath: "/usr/bin/chromium", args: ["--no-sandbox"] });
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 860 } });
  const consoleErrors = [];
  page.on("pageerror", (e) => consoleErrors.push(e.message));
  await page.goto(base);

  // Frames arrive and change.
  const frameNo = () => page.$eval("#frame", (img) => Number(img.dataset.frame ?? -1));
  await until("the first frame", async () => (await frameNo()) >= 0, 60_000);
  const first = await frameNo();
  // The stream swaps the image's source (and revokes the old one) as each
  // frame lands, which rejects a decode still under way: read the frame
  // only once a decode finishes with the source it started on.
  const pixels = () => page.$eval("#frame", async (img) => {
    for (let attempt = 0; ; attempt++) {
      const src = img.src;
      const decoded = await img.decode().then(() => img.src === src, () => false);
      if (!decoded) {
        if (attempt >= 50) throw new Error(`no frame decoded in ${attempt} tries`);
        await new Promise((r) => setTimeout(r, 20));
        continue;
      }
      const c = document.createElement("canvas");
      c.width = img.naturalWidth;
      c.height = img.naturalHeight;
      const g = c.getContext("2d");
      g.drawImage(img, 0, 0);
      return Array.from(g.getImageData(0, 0, c.width, c.height).data);
    }
  });
  const a = await pixels();
  await until("five more frames", async () => (await frameNo()) >= first + 5);
  const b = await pixels();
  let changed = 0;
  for (let i = 0; i < a.length; i += 4) if (Math.abs(a[i] - b[i]) + Math.abs(a[i + 1] - b[i + 1]) > 24) changed++;
  check(changed > 100, `frames change as the hair moves (${changed} pixels of frame ${first} differ 5 frames on)`);
  const rate = await page.textContent("#rate");
  check(/[0-9.]+ fps · [0-9]+ ms a frame/.test(rate), `the frame rate shows: "${rate}"`);
  // The picture shows hair: many pixels unlike the backdrop (the corner).
  let unlike = 0;
  for (let i = 0; i < b.length; i += 4) if (Math.abs(b[i] - b[0]) + Math.abs(b[i + 1] - b[1]) + Math.abs(b[i + 2] - b[2]) > 60) unlike++;
  check(unlike > 0.08 * (b.length / 4), `the frame shows hair (${(100 * unlike / (b.length / 4)).toFixed(0)}% not backdrop)`);

  const name = (await page.textContent("#session-name")).trim();
  const id = name.split("/")[1];
  check(name.startsWith("sessions/"), `the page made a session (${name})`);

  // Water where clicked: the wet nodes lie near the brush's hit.
  await page.check("input[name=tool][value=water]");
  const box = await page.locator("#live-frame").boundingBox();
  const px = box.x + 0.5 * box.width, py = box.y + 0.3 * box.height;
  // One short press: one spray.
  await page.mouse.move(px, py);
  await page.mouse.down();
  await page.waitForTimeout(40);
  await page.mouse.up();
  const hit = await until("a brush hit", () => page.$eval("#live-frame", (f) => f.dataset.hitPoint && f.dataset));
  check(hit.hit === "hair", `the brush hit ${hit.hit} (the top of the head is hair)`);
  const point = JSON.parse(hit.hitPoint);
  const s = await nodeStates(name);
  const wet = [], dry = [];
  for (let i = 0; i < s.wetness.length; i++) (s.wetness[i] > 0.02 ? wet : dry).push(i);
  const far = Math.max(...wet.map((i) => dist(point, s.local, i)));
  check(wet.length > 0 && wet.length < 0.2 * s.wetness.length,
    `water wet ${wet.length} of ${s.wetness.length} nodes`);
  // Sphere 4 cm, soft edge 2 cm, and the hair moved on since: 8 cm.
  check(far < 0.08, `every wet node lies within 8 cm of the hit (farthest ${(100 * far).toFixed(1)} cm)`);
  check(dry.some((i) => dist(point, s.local, i) > 0.15), "hair 15 cm from the hit stays dry");
  check((await page.textContent("#brush-result")).includes("Water on the hair"), "the page says where the water went");
  // Holding longer adds more.
  const total = (w) => w.reduce((a, b) => a + b, 0);
  const once = total(s.wetness);
  await page.mouse.down();
  await page.waitForTimeout(800);
  await page.mouse.up();
  const held = total((await nodeStates(name)).wetness);
  check(held > 1.5 * once, `holding the brush 0.8 s adds water (total wetness ${once.toFixed(1)} -> ${held.toFixed(1)})`);

  // The wind slider reaches the session's environment.
  await page.$eval("#wind", (e) => { e.value = "5"; e.dispatchEvent(new Event("input")); });
  await until("wind 5 m/s in the session", async () =>
    (await call("GetSession", { name }, id)).session.environment.wind.speed === 5);
  check(true, "wind 5 m/s reached the session");

  // The dryer blows from where the pointer is while held.
  await page.check("input[name=tool][value=dryer]");
  await page.mouse.move(px, py);
  await page.mouse.down();
  const dryer = await until("the dryer on", async () => {
    const d = (await call("GetSession", { name }, id)).session.environment.dryer;
    return d.on && d;
  });
  const o = dryer.origin;
  check(Math.hypot(o.x - point.x, o.y - point.y, o.z - point.z) < 0.4,
    `the dryer's nozzle is by the hair pointed at (${["x", "y", "z"].map((k) => o[k].toFixed(2))})`);
  await page.mouse.up();
  await until("the dryer off", async () => !(await call("GetSession", { name }, id)).session.environment.dryer.on);
  check(true, "releasing turns the dryer off");

  // Shift+drag turns the head: the roots move with it (the most-moved
  // root: those on the crown lie near the axis of a turn).
  const roots = (st) => st.global.filter((_, k) => Math.floor(k / 3) % st.perWisp === 0);
  const before = roots(await nodeStates(name));
  await page.keyboard.down("Shift");
  await page.mouse.move(px, py);
  await page.mouse.down();
  for (let k = 1; k <= 10; k++) await page.mouse.move(px + 10 * k, py);
  await page.mouse.up();
  await page.keyboard.up("Shift");
  const moved = await until("the head to turn", async () => {
    const now = roots(await nodeStates(name));
    let most = 0;
    for (let k = 0; k < now.length; k += 3)
      most = Math.max(most, Math.hypot(now[k] - before[k], now[k + 1] - before[k + 1], now[k + 2] - before[k + 2]));
    return most > 0.02 && most;
  });
  check(moved > 0.02, `Shift+drag turned the head (a root moved ${(100 * moved).toFixed(1)} cm)`);

  // Before / after: a second session, drawn beside the live one.
  const sessionsBefore = (await call("ListSessions", {})).sessions.length;
  await page.click("#keep");
  await page.waitForSelector("#before:not([hidden])", { timeout: 30_000 });
  await until("the before image", () => page.$eval("#before-img", (i) => i.complete && i.naturalWidth > 0));
  const listed = await call("ListSessions", {});
  check(listed.sessions.length === sessionsBefore + 1,
    `"keep a before copy" made a second session (${sessionsBefore} -> ${listed.sessions.length} listed)`);

  await page.screenshot({ path: `${out}/salon.png` });
  console.log(`screenshot: ${out}/salon.png`);

  // Save image: a PNG at twice the live size.
  const [download] = await Promise.all([page.waitForEvent("download", { timeout: 60_000 }), page.click("#save")]);
  const png = readFileSync(await download.path());
  check(png.subarray(1, 4).toString() === "PNG" && png.readUInt32BE(16) === 1280 && png.readUInt32BE(20) === 960,
    `"save image" downloads a 1280x960 PNG (${download.suggestedFilename()}, ${png.length} bytes)`);

  // A crash and restart of hairsimd: the page comes back to the same
  // session, its water still on it.
  if (restart) {
    const wetBefore = (await nodeStates(name)).wetness.reduce((x, y) => x + y, 0);
    const n0 = await frameNo();
    execFileSync(restart, { stdio: "inherit" });
    // A new stream counts its frames from 0 again.
    await until("frames after the restart", async () => {
      const n = await frameNo();
      return n >= 0 && n < n0 && (await page.textContent("#connection")) === "live";
    }, 60_000);
    await until("the error banner to clear", async () => !(await page.isVisible("#error")), 20_000);
    check((await page.textContent("#session-name")).trim() === name, "after a restart the page shows the same session");
    const wetAfter = (await nodeStates(name)).wetness.reduce((x, y) => x + y, 0);
    check(wetAfter > 0.5 * wetBefore, `the restarted session is still wet (${wetBefore.toFixed(1)} -> ${wetAfter.toFixed(1)})`);
  }

  // A session that is gone: a readable message and a way on, not a blank page.
  const lost = await browser.newPage();
  await lost.goto(`${base}?session=no-such-session`);
  await lost.waitForSelector("#error:not([hidden])", { timeout: 20_000 });
  const message = await lost.textContent("#error-text");
  check(/session is gone/i.test(message) && message.includes("no-such-session"), `a gone session reads "${message}"`);
  check(await lost.isVisible("#error-new"), "and offers to start a new head of hair");
  await lost.screenshot({ path: `${out}/salon-error.png` });
  check(consoleErrors.length === 0, `no script errors (${consoleErrors.join("; ")})`);
} finally {
  await browser.close();
}
if (failures > 0) {
  console.error(`salon test: ${failures} checks failed`);
  process.exit(1);
}
console.log("salon test: all checks passed");
