// node bench_browsers.mjs URL CHROMIUM N SECONDS
// For tests/bench/bench_bridge.py: N headless Chromium pages of the web
// console on the bridge at URL for SECONDS. RESULT: the PlantStates each
// page's plot holds at the end (its sliding window).
import puppeteer from "puppeteer-core";

const [url, chromium, n, seconds] = process.argv.slice(2);
const browser = await puppeteer.launch({ executablePath: chromium, headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run"] });
const pages = [];
for (let i = 0; i < Number(n); i++) {
  const p = await browser.newPage();
  await p.setViewport({ width: 1280, height: 900 });
  await p.goto(url, { waitUntil: "load" });
  pages.push(p);
}
console.log("READY");
await new Promise((r) => setTimeout(r, Number(seconds) * 1000));
const held = [];
for (const p of pages) held.push(await p.evaluate(() => window.pamConsole.state.t.length));
await browser.close();
console.log("RESULT " + JSON.stringify({ held }));
process.exit(0);
