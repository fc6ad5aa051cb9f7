// Opens a dynfts log in Foxglove Studio with the project's layout, in headless Chromium,
// and checks from the page that every panel of the layout is there with its title, every
// plotted series is in its legend and draws on its own (the others hidden, the legend
// hidden, pixels of its colour counted), and the log panel lists the FMU's messages.
// Saves a screenshot. Usage: node check.js LOG.mcap LAYOUT.json SCREENSHOT.png
// LOG may be ws://127.0.0.1:PORT instead, a live run (`dynfts run --live`), which Studio
// reaches through proxy.js; its log rows are not required (they are sent before Studio
// can subscribe, and a live connection does not replay them).
// Exit status 0 when every check holds; the report is JSON on stdout. Each phase is marked on
// stderr with its time; the check gives up, naming the phase, after CHECK_DEADLINE_S (480) s.
const { spawn } = require("child_process");
const fs = require("fs");
const os = require("os");
const path = require("path");
const puppeteer = require("puppeteer-core");
const { PNG } = require("pngjs");

const [mcap, layoutPath, shotPath] = process.argv.slice(2);
const chromium = process.env.CHROMIUM || "/usr/bin/chromium";
const layout = JSON.parse(fs.readFileSync(layoutPath, "utf8"));
const MIN_PIXELS = 200; // a series with data draws far more; a legend swatch is hidden

function rgb(css) {
  const m = /rgba?\((\d+), (\d+), (\d+)/.exec(css || "");
  return m ? [Number(m[1]), Number(m[2]), Number(m[3])] : null;
}

function hue([r, g, b]) {
  const max = Math.max(r, g, b);
  const d = max - Math.min(r, g, b);
  if (d === 0) return 0;
  const h = max === r ? (g - b) / d : max === g ? 2 + (b - r) / d : 4 + (r - g) / d;
  return (h * 60 + 360) % 360;
}

/// Pixels drawn in `colour`: by hue for a colour (lines are antialiased and thin, so their
/// pixels are lighter or darker than the swatch), by darkness for black; the canvas's
/// background, grid and tick labels are grey.
function countColour(png, colour) {
  const grey = Math.max(...colour) - Math.min(...colour) < 20;
  const h0 = hue(colour);
  let n = 0;
  for (let i = 0; i < png.data.length; i += 4) {
    const p = [png.data[i], png.data[i + 1], png.data[i + 2]];
    const chroma = Math.max(...p) - Math.min(...p);
    if (grey) {
      if (chroma < 25 && Math.max(...p) < 50) n++;
    } else if (chroma >= 40) {
      const dh = Math.abs(hue(p) - h0);
      if (Math.min(dh, 360 - dh) <= 15) n++;
    }
  }
  return n;
}

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const t0 = Date.now();
let phase = "starting";
/// Marks the phase on stderr with the seconds since the start, so a slow or stuck run says where.
function mark(what) {
  phase = what;
  console.error(`check.js ${((Date.now() - t0) / 1000).toFixed(1)} s: ${what}`);
}

const children = [];

/// Starts `script` with `args` and a port file; resolves to [process, its port].
async function start(script, args) {
  const portFile = path.join(os.tmpdir(), `dynfts-foxglove-port-${process.pid}-${script}`);
  const child = spawn(process.execPath, [path.join(__dirname, script), ...args, portFile], { stdio: "inherit" });
  children.push(child);
  for (let i = 0; i < 100 && !fs.existsSync(portFile); i++) await sleep(50);
  const port = fs.readFileSync(portFile, "utf8");
  fs.unlinkSync(portFile);
  return [child, port];
}

async function main() {
  const live = mcap.startsWith("ws://") ? new URL(mcap) : null;
  const [server, port] = await start("serve.js", [__dirname, __dirname,
    live ? __filename : path.resolve(mcap), path.resolve(layoutPath)]);
  const [relay, relayPort] = live ? await start("proxy.js", [live.port]) : [null, null];
  mark("launching Chromium");
  const browser = await puppeteer.launch({
    executablePath: chromium,
    headless: true,
    // A DevTools call that hangs fails the check in time to say where (see the watchdog).
    protocolTimeout: 120000,
    args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
      "--disable-background-networking", "--disable-component-update", "--disable-sync",
      "--window-size=1600,1000"],
  });
  const report = { panels: {}, errors: [] };
  try {
    const page = await browser.newPage();
    await page.setViewport({ width: 1600, height: 1000 });
    page.on("pageerror", (e) => report.errors.push(String(e)));
    const base = `http://127.0.0.1:${port}`;
    const source = live
      ? `ds=foxglove-websocket&ds.url=${encodeURIComponent(`ws://127.0.0.1:${relayPort}`)}`
      : `ds=remote-file&ds.url=${encodeURIComponent(`${base}/demo.mcap`)}`;
    const url = `${base}/index.html?${source}&layoutId=dynfts`;
    mark(`loading ${url}`);
    await page.goto(url, { waitUntil: "load", timeout: 180000 });
    // Loading the 56 MB bundle and the file is slow on 2 cores: wait for the log panel's
    // rows and every plot's canvas.
    mark("waiting for the layout's canvases");
    const plots = Object.keys(layout.configById).filter((k) => k.startsWith("Plot!")).length;
    await page.waitForFunction((plots) => document.querySelectorAll("canvas").length >= plots &&
      window.dynftsBooted === true, { timeout: 240000 }, plots);
    // A live run's plots fill as it goes: give them the time of an impact or two.
    mark("letting the plots fill");
    await sleep(live ? 20000 : 8000);
    if (relay) {
      // Hold the live stream: a page that redraws for every message answers DevTools slowly
      // (on CI, past the test's 10 minutes). The plots keep what came in live.
      mark("holding the live stream");
      relay.kill("SIGUSR2");
      await sleep(2000);
    }
    mark("taking the screenshot");
    await page.screenshot({ path: shotPath });
    for (const [id, config] of Object.entries(layout.configById)) {
      mark(`checking ${id}`);
      const panel = await page.$(`[data-testid="panel-mouseenter-container ${id}"]`);
      const entry = { present: panel !== null };
      report.panels[id] = entry;
      if (!panel) continue;
      const text = await panel.evaluate((e) => e.innerText);
      if (config.title) entry.title = text.includes(config.title);
      if (id.startsWith("RosOut")) {
        entry.rows = (text.match(/initialised: /g) || []).length;
        continue;
      }
      entry.series = {};
      const labels = (config.paths || []).map((p) => p.label || p.value);
      for (const [i, label] of labels.entries()) {
        // Show series i alone, legend hidden, then count its colour on the canvas.
        const colour = await panel.evaluate(async (e, i) => {
          const boxes = [...e.querySelectorAll('[title="Toggle visibility"]')];
          const set = (j, on) => {
            const input = boxes[j].querySelector("input");
            if (input.checked !== on) input.click();
          };
          boxes.forEach((_, j) => set(j, j === i));
          const c = getComputedStyle(boxes[i]).color;
          return c;
        }, i);
        // Count once the canvas has redrawn: a loaded machine can take longer than one wait.
        let png = null;
        const c = rgb(colour);
        for (let attempt = 0; attempt < 5; attempt++) {
          await sleep(1500);
          const legend = await panel.$('[class*="rootFloating"]');
          if (legend) await legend.evaluate((e) => { e.style.visibility = "hidden"; });
          const canvas = await panel.$("canvas");
          const shot = await canvas.screenshot();
          if (process.env.DEBUG_SHOTS) fs.writeFileSync(path.join(os.tmpdir(), `${id}-${i}.png`), shot);
          png = PNG.sync.read(shot);
          if (legend) await legend.evaluate((e) => { e.style.visibility = ""; });
          if (!c || countColour(png, c) >= MIN_PIXELS) break;
        }
        const inLegend = text.includes(label);
        entry.series[label] = { inLegend, colour, pixels: c ? countColour(png, c) : 0 };
      }
      await panel.evaluate((e) => {
        for (const b of e.querySelectorAll('[title="Toggle visibility"] input')) {
          if (!b.checked) b.click();
        }
      });
    }
  } finally {
    mark("closing Chromium");
    await browser.close();
    server.kill();
    if (relay) relay.kill();
  }
  const failures = [];
  for (const [id, p] of Object.entries(report.panels)) {
    if (!p.present) failures.push(`${id}: not on the page`);
    if (p.title === false) failures.push(`${id}: its title is not shown`);
    if (!live && p.rows !== undefined && p.rows < 1) failures.push(`${id}: no log rows`);
    for (const [label, s] of Object.entries(p.series || {})) {
      if (!s.inLegend) failures.push(`${id}: '${label}' is not in the legend`);
      if (s.pixels < MIN_PIXELS) failures.push(`${id}: '${label}' draws ${s.pixels} pixels`);
    }
  }
  report.failures = failures;
  console.log(JSON.stringify(report, null, 1));
  process.exit(failures.length === 0 ? 0 : 1);
}

// The caller's timeout would end this process silently: end it first, naming the phase.
const DEADLINE_S = Number(process.env.CHECK_DEADLINE_S || 480);
setTimeout(() => {
  console.error(`check.js: still ${phase} after ${DEADLINE_S} s; giving up`);
  // The helpers share this process's stdout and stderr: the caller waits for them too.
  for (const child of children) child.kill();
  process.exit(3);
}, DEADLINE_S * 1000).unref();

main().catch((e) => {
  console.error(`check.js: failed while ${phase}:`, e);
  process.exit(2);
});
