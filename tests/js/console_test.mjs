// node console_test.mjs URL CHROMIUM PAMCTL PID DOMAIN SCREENSHOT
// Headless Chromium (puppeteer-core) loads the web console from the bridge
// at URL: the X_M plot's last value changes over two seconds while the
// example PID controller (PID, started here) moves the plant; a separation
// injected with `pamctl disturb separate` shows the trip and its cause; the
// console's reset button brings the state back to normal. Saves a
// screenshot of the tripped console to SCREENSHOT. RESULT: what was seen.
import { execFileSync, spawn } from "node:child_process";
import puppeteer from "puppeteer-core";

const [url, chromium, pamctl, pid, domain, shot] = process.argv.slice(2);
const r = {};
const sleep = (ms) => new Promise((res) => setTimeout(res, ms));
const browser = await puppeteer.launch({
  executablePath: chromium, headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run"],
});
let ctl = null;
try {
  const page = await browser.newPage();
  page.on("console", (m) => console.log("page: " + m.text()));
  page.on("pageerror", (e) => console.log("page error: " + e.message));
  await page.setViewport({ width: 1280, height: 900 });
  await page.goto(url, { waitUntil: "load" });
  const text = (sel) => page.$eval(sel, (e) => e.textContent);
  const last = () => page.evaluate(() => window.pamConsole.plotLast("xm"));
  await page.waitForFunction(() => window.pamConsole.plotLast("xm") !== null, { timeout: 30000 });
  r.state_before = await text("#safety-state");
  r.xm_before = await last();
  ctl = spawn(pid, ["0.8", "--domain", domain, "--duration", "120", ...(process.getuid() === 0 ? ["--priority", "20"] : [])],
    { stdio: "ignore" });
  await sleep(2000);
  r.xm_after_2s = await last();
  r.last_xm_text = await text("#last-xm");
  r.faults_visible = await page.$eval("#faults", (e) => !e.hidden);

  r.state_before_separation = await text("#safety-state");
  execFileSync(pamctl, ["--domain", domain, "disturb", "separate"], { stdio: "inherit" });
  await page.waitForFunction(() => document.getElementById("safety-state").textContent === "TRIPPED",
    { timeout: 20000 });
  await page.waitForFunction(() => document.querySelector("#trip-list li") !== null, { timeout: 20000 });
  r.state_tripped = await text("#safety-state");
  r.cause_shown = await text("#safety-cause");
  r.trip_listed = await page.$eval("#trip-list li", (e) => e.dataset.cause);
  await sleep(1200); // let the plots show the trip
  await page.screenshot({ path: shot });

  // the reset is refused until the arm is at rest: press until it is not
  r.reset_presses = 0;
  for (let i = 0; i < 30; i++) {
    await page.click("#btn-reset");
    r.reset_presses++;
    try {
      await page.waitForFunction(() => document.getElementById("safety-state").textContent === "NORMAL",
        { timeout: 1500 });
      break;
    } catch { /* still tripped: try again */ }
  }
  r.state_after_reset = await text("#safety-state");
  r.log = await page.$$eval("#log li", (ls) => ls.map((l) => l.textContent).slice(0, 12));
} finally {
  if (ctl) ctl.kill("SIGTERM");
  await browser.close();
}
console.log("RESULT " + JSON.stringify(r));
process.exit(0);
