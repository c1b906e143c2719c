// Opens a viewer written by `crowdfit render viewer` in headless Chromium and checks it
// against the CSV files it was made from. Run by the cli test `viewer.rs`:
//
//   node tools/viewer-test/check.mjs SPEC.json
//
// SPEC: { html, csv: [one per panel], frame, click: true, click_ids: [ids] (optional),
//         screenshot: PATH, measure_ms: N (optional), chromium: PATH (optional) }
// Prints one JSON object of measurements; exits 1 with a message on the first mismatch.
import { readFileSync } from "node:fs";
import { pathToFileURL } from "node:url";
import { chromium } from "playwright-core";

const spec = JSON.parse(readFileSync(process.argv[2], "utf8"));
const fail = (msg) => {
  console.error(`viewer check failed: ${msg}`);
  process.exit(1);
};

// The rows of an annotated CSV at one frame, by person id: action ("none" when empty)
// and target. Ids and fields are plain (crowdfit writes no quotes for them) or quoted.
function rowsAt(path, frame) {
  const lines = readFileSync(path, "utf8").split(/\r?\n/);
  const split = (l) => {
    const out = [];
    let cur = "", quoted = false;
    for (let i = 0; i < l.length; i++) {
      const c = l[i];
      if (quoted) {
        if (c === '"' && l[i + 1] === '"') { cur += '"'; i++; }
        else if (c === '"') quoted = false;
        else cur += c;
      } else if (c === '"') quoted = true;
      else if (c === ",") { out.push(cur); cur = ""; }
      else cur += c;
    }
    out.push(cur);
    return out;
  };
  const head = split(lines[0]);
  const col = (n) => head.indexOf(n);
  const [cf, ci, ck, ca, ct] = ["frame", "id", "kind", "action", "target"].map(col);
  const out = new Map();
  for (const l of lines.slice(1)) {
    if (!l) continue;
    const v = split(l);
    if (Number(v[cf]) !== frame || v[ck] !== "person") continue;
    out.set(v[ci], { action: v[ca] || "none", target: ct >= 0 ? v[ct] || "" : "" });
  }
  return out;
}

const browser = await chromium.launch({
  executablePath: spec.chromium || "/usr/bin/chromium",
  args: ["--no-sandbox", "--disable-dev-shm-usage"],
});
const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
const errors = [];
page.on("pageerror", (e) => errors.push(String(e)));
page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
const t0 = Date.now();
await page.goto(pathToFileURL(spec.html).href);
await page.waitForFunction(() => window.crowdfitViewer && window.crowdfitViewer.ready, null, { timeout: 60000 });
const result = { open_ms: Date.now() - t0 };
if (errors.length) fail(`the page reported errors: ${errors.join("; ")}`);

if (spec.frame !== undefined) {
  await page.evaluate((f) => window.crowdfitViewer.seek(f), spec.frame);
  const drawn = await page.evaluate(() => window.crowdfitViewer.drawn());
  if (drawn.length !== spec.csv.length) fail(`${drawn.length} panels for ${spec.csv.length} files`);
  let agents = 0;
  drawn.forEach((panel, i) => {
    if (panel.frame !== spec.frame) fail(`panel ${i} drew frame ${panel.frame}, not ${spec.frame}`);
    const want = rowsAt(spec.csv[i], spec.frame);
    if (panel.agents.length !== want.size)
      fail(`panel ${i} (${panel.label}) drew ${panel.agents.length} agents; ${spec.csv[i]} has ${want.size} at frame ${spec.frame}`);
    for (const a of panel.agents) {
      const w = want.get(a.id);
      if (!w) fail(`panel ${i} drew ${a.id}, who is not in ${spec.csv[i]} at frame ${spec.frame}`);
      if (w.action !== a.action) fail(`panel ${i}: ${a.id} drawn doing ${a.action}, the CSV says ${w.action}`);
      if (w.target !== a.target) fail(`panel ${i}: ${a.id} drawn directed at "${a.target}", the CSV says "${w.target}"`);
      agents++;
    }
  });
  result.frame = spec.frame;
  result.agents_checked = agents;
  if (spec.click) {
    // Click the agent with the rarest action on the first panel (something worth seeing).
    const first = drawn[0].agents;
    if (!first.length) fail(`no agent at frame ${spec.frame} to click`);
    const pick = first.find((a) => a.action !== "none") || first[0];
    await page.mouse.click(pick.x, pick.y);
    const sel = await page.evaluate(() => window.crowdfitViewer.selected());
    if (sel !== pick.id) fail(`clicked ${pick.id} at (${pick.x}, ${pick.y}); the page selected ${sel}`);
    const id = await page.textContent("#sel-id");
    if (id !== pick.id) fail(`the panel shows ${id}, not ${pick.id}`);
    const table = await page.textContent("#sel-actions");
    drawn.forEach((panel, i) => {
      const a = panel.agents.find((x) => x.id === pick.id);
      if (!a || !table.includes(a.action)) fail(`the panel does not show ${pick.id}'s ${a && a.action} of panel ${i}`);
    });
    result.clicked = pick.id;
    result.clicked_action = pick.action;
    result.explained = (await page.$("#sel-explain")) !== null;
    // Keyboard: one frame on, one second back.
    await page.keyboard.press("ArrowRight");
    if ((await page.evaluate(() => window.crowdfitViewer.frame())) !== spec.frame + 1) fail("→ did not step a frame");
    await page.keyboard.press("ArrowLeft");
    await page.keyboard.press("Space");
    if (!(await page.evaluate(() => window.crowdfitViewer.playing()))) fail("space did not start playing");
    await page.keyboard.press("Space");
    await page.evaluate((f) => window.crowdfitViewer.seek(f), spec.frame);
  }
  // Click these agents in turn: each is selected and shown without an error.
  for (const id of spec.click_ids || []) {
    const a = drawn[0].agents.find((x) => x.id === id);
    if (!a) fail(`no agent ${JSON.stringify(id)} drawn at frame ${spec.frame}`);
    await page.mouse.click(a.x, a.y);
    const sel = await page.evaluate(() => window.crowdfitViewer.selected());
    if (sel !== id) fail(`clicked ${JSON.stringify(id)}; the page selected ${JSON.stringify(sel)}`);
    if ((await page.textContent("#sel-id")) !== id) fail(`the panel does not show ${JSON.stringify(id)}`);
    if (errors.length) fail(`clicking ${JSON.stringify(id)}: ${errors.join("; ")}`);
  }
  result.clicked_ids = (spec.click_ids || []).length;
}
if (spec.screenshot) await page.screenshot({ path: spec.screenshot });
if (spec.measure_ms) {
  result.measure = await page.evaluate((ms) => window.crowdfitViewer.measure(ms, 1), spec.measure_ms);
}
if (errors.length) fail(`the page reported errors: ${errors.join("; ")}`);
await browser.close();
console.log(JSON.stringify(result));
