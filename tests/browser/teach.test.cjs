// The teaching page as a person uses it (issue 17), in Debian's chromium driven by
// playwright-core: `oe3d serve` on a fresh memory with the mOSD learn scenes; open a scene,
// click an object, type a name (taught: a new category), teach a second object of another
// scene, open a third scene and find the taught categories among its answers, correct one
// wrong answer by clicking it, and check the memory file with `oe3d categories --json`.
// Run by run.sh (which decides SKIPPED); prints "N passed, 0 failed" or exits 1 at the first
// failed check. Screenshots after each step go to OE3D_SCREENSHOTS when set.
'use strict';

const {spawn, execFileSync} = require('child_process');
const fs = require('fs');
const os = require('os');
const path = require('path');
const {chromium} = require(path.join(process.env.OE3D_NODE_MODULES, 'playwright-core'));

const CLI = process.env.OE3D_CLI;
const SCENES = path.join(process.env.OE3D_DATA_DIR, 'mosd_learn');
// learn0: two boxes (the larger taught as box); learn42: a round tin with a small box on it (the
// tin taught); learn14: three boxes, a scene neither was taught from, some of whose boxes are
// answered tin: the wrong answer corrected.
const TEACH = [
  {scene: 'learn0.pcd', object: 0, category: 'box'},
  {scene: 'learn42.pcd', object: 0, category: 'tin'},
];
const OTHER = 'learn14.pcd';

const work = fs.mkdtempSync(path.join(os.tmpdir(), 'oe3d-browser-'));
const shots = process.env.OE3D_SCREENSHOTS || path.join(work, 'shots');
if (process.env.OE3D_SCREENSHOTS) fs.mkdirSync(shots, {recursive: true});
const memory = path.join(work, 'memory.oe3d');
let passed = 0;
const t0 = Date.now();
let server = null;
let browser = null;

function check(condition, what) {
  if (!condition) throw new Error(`check failed: ${what}`);
  passed += 1;
  console.log(`ok ${passed} - ${what} (${((Date.now() - t0) / 1000).toFixed(1)} s)`);
}

function startServer() {
  return new Promise((resolve, reject) => {
    server = spawn(CLI, ['serve', memory, '--scenes', SCENES, '--port', '0', '--create'],
                   {stdio: ['ignore', 'pipe', 'inherit']});
    let out = '';
    const timer = setTimeout(() => reject(new Error('oe3d serve did not start in 20 s')), 20000);
    server.stdout.on('data', (chunk) => {
      out += chunk;
      const m = out.match(/listening on (http:\/\/127\.0\.0\.1:\d+\/)/);
      if (m) {
        clearTimeout(timer);
        resolve(m[1]);
      }
    });
    server.on('exit', (code) => reject(new Error(`oe3d serve exited with ${code}: ${out}`)));
  });
}

// Only when asked for (docs/serve.md's pictures): a full-page PNG costs a second or two on the
// loaded machine.
async function shot(page, name) {
  if (!process.env.OE3D_SCREENSHOTS) return;
  await page.screenshot({path: path.join(shots, name), fullPage: true});
}

async function openScene(page, name) {
  await page.click(`#scene-list button[data-scene="${name}"]`);
  await page.waitForFunction(
      (n) => document.getElementById('scene-title').dataset.scene === n &&
          document.querySelectorAll('#object-list li').length > 0,
      name, {timeout: 30000});
}

// Clicks object `index` of the scene on screen where a person would: a pixel of its mask, in
// the middle row of its outline, as the canvas shows it.
async function clickObject(page, index) {
  const point = await page.evaluate((i) => {
    const object = state.scene.objects[i];
    const run = object.mask[Math.floor(object.mask.length / 2)];
    const canvas = document.getElementById('image-canvas');
    const rect = canvas.getBoundingClientRect();
    const x = (run[1] + run[2]) / 2 + 0.5, y = run[0] + 0.5;
    return {x: rect.left + x * rect.width / canvas.width, y: rect.top + y * rect.height / canvas.height};
  }, index);
  await page.mouse.click(point.x, point.y);
  await page.waitForFunction(
      (i) => !document.getElementById('object-panel').hidden &&
          document.getElementById('object-panel').dataset.object === String(i),
      index, {timeout: 5000});
}

async function answers(page) {
  return page.$$eval('#object-list li', (items) => items.map((li) => li.dataset.category));
}

async function waitMessage(page, prefix) {
  await page.waitForFunction(
      (p) => document.getElementById('message').textContent.startsWith(p), prefix,
      {timeout: 30000});
  return page.textContent('#message');
}

async function main() {
  const started = Date.now();
  const url = await startServer();
  console.log(`# server up (${((Date.now() - t0) / 1000).toFixed(1)} s)`);
  browser = await chromium.launch({
    executablePath: process.env.OE3D_CHROMIUM,
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
           '--disable-background-networking', '--disable-component-update', '--disable-sync',
           '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
  console.log(`# chromium up (${((Date.now() - t0) / 1000).toFixed(1)} s)`);
  const page = await browser.newPage({viewport: {width: 1440, height: 1000}});
  const errors = [];
  page.on('pageerror', (error) => errors.push(error.message));
  await page.goto(url);
  console.log(`# page loaded (${((Date.now() - t0) / 1000).toFixed(1)} s)`);
  await page.waitForSelector('body[data-ready="1"]', {timeout: 20000});
  check((await page.$$('#scene-list button')).length === 45, 'the page lists the 45 learn scenes');
  check(await page.isVisible('#no-categories'), 'a fresh memory knows nothing');
  await shot(page, '1-start.png');

  // Teach: click an object, type its name.
  for (const [step, t] of TEACH.entries()) {
    await openScene(page, t.scene);
    if (step === 0) {
      const all = await answers(page);
      check(all.every((c) => c === 'unknown'), `every object of ${t.scene} is Unknown at first`);
      await shot(page, '2-unknown.png');
    }
    await clickObject(page, t.object);
    await page.fill('#category-input', t.category);
    await page.press('#category-input', 'Enter');
    const text = await waitMessage(page, 'Taught');
    check(text.includes(`as ${t.category} (new category)`), `taught ${t.scene} object ${t.object} as ${t.category}`);
    const shown = await answers(page);
    check(shown[t.object] === t.category, `its answer is now ${t.category}`);
    await shot(page, `${3 + step}-taught-${t.category}.png`);
  }
  const rows = await page.$$eval('#category-table tbody tr', (trs) => trs.map((tr) => tr.dataset.category));
  check(rows.length === 2 && rows.includes('box') && rows.includes('tin'),
        'the categories table shows box and tin');

  // Another scene: the taught categories among the answers.
  await openScene(page, OTHER);
  const other = await answers(page);
  console.log(`# ${OTHER} answers: ${other.join(', ')}`);
  check(other.includes('box') && other.includes('tin'),
        `${OTHER}'s answers include both taught categories`);
  // Turn the 3D view with the mouse once its points are in.
  await page.waitForFunction(() => state.three === null || state.three.points !== null,
                             null, {timeout: 20000});
  const box = await page.locator('#three-view canvas').boundingBox().catch(() => null);
  if (box) {
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.down();
    await page.mouse.move(box.x + box.width / 2 + 120, box.y + box.height / 2 + 40, {steps: 5});
    await page.mouse.up();
  }
  await shot(page, '5-other-scene.png');

  // Correct a wrong answer: every object of learn14 is a box; the first one answered tin.
  const wrong = other.indexOf('tin');
  const was = 'tin';
  const right = 'box';
  await clickObject(page, wrong);
  check(await page.isVisible('#correct-button'), 'a recognized object offers a correction');
  await page.fill('#category-input', right);
  const clicked = Date.now();
  await page.click('#correct-button');
  const corrected = await waitMessage(page, 'Corrected');
  const roundTrip = Date.now() - clicked;
  console.log(`# correction round trip in the browser: ${roundTrip} ms`);
  check(corrected.includes(`as ${right}`), `corrected object ${wrong} of ${OTHER} from ${was} to ${right}`);
  check((await answers(page))[wrong] === right, `its answer is now ${right}`);
  await shot(page, '6-corrected.png');

  // A bad name is refused with a reason and changes nothing.
  await clickObject(page, wrong === 0 ? 1 : 0);
  await page.fill('#category-input', 'unknown');
  await page.press('#category-input', 'Enter');
  await page.waitForFunction(() => document.getElementById('message').className === 'error');
  check((await page.textContent('#message')).includes('reserved'), 'the name "unknown" is refused with its reason');

  // The memory file, as another program sees it.
  const listed = JSON.parse(execFileSync(CLI, ['categories', memory, '--json']));
  const counts = Object.fromEntries(listed.categories.map((c) => [c.name, c.instances]));
  console.log(`# oe3d categories: ${JSON.stringify(counts)}`);
  check(Object.keys(counts).length === 2, 'oe3d categories lists two categories');
  check(counts[right] === 2 && counts[was] === 1, `${right} has 2 instances (taught + corrected), ${was} 1`);
  const table = await page.$$eval('#category-table tbody tr', (trs) =>
      Object.fromEntries(trs.map((tr) => [tr.dataset.category, Number(tr.children[1].textContent)])));
  check(JSON.stringify(table) === JSON.stringify(Object.fromEntries(
      Object.keys(table).map((k) => [k, counts[k]]))), 'the page shows the same counts');

  // Rename and forget from the category table (the page asks with a prompt and a confirm).
  page.once('dialog', (dialog) => dialog.accept('round tin'));
  await page.click('#category-table tr[data-category="tin"] button.rename');
  await waitMessage(page, 'Renamed');
  page.once('dialog', (dialog) => dialog.accept());
  await page.click('#category-table tr[data-category="round tin"] button.forget');
  await waitMessage(page, 'Forgot');
  const after = JSON.parse(execFileSync(CLI, ['categories', memory, '--json'])).categories;
  check(after.length === 1 && after[0].name === 'box' && after[0].instances === 2,
        'renamed tin to round tin, then forgot it: oe3d categories lists box 2 alone');
  const answersAfter = await answers(page);
  check(answersAfter.every((c) => c === 'box'), 'every answer of learn14 is box once tin is forgotten');
  check(errors.length === 0, `no script errors in the page (${errors.join('; ')})`);
  console.log(`# browser test took ${((Date.now() - started) / 1000).toFixed(1)} s`);
}

main().then(
    async () => {
      await browser.close();
      server.kill('SIGTERM');
      if (!process.env.OE3D_SCREENSHOTS) fs.rmSync(work, {recursive: true, force: true});
      console.log(`${passed} passed, 0 failed`);
      process.exit(0);
    },
    async (error) => {
      console.error(error.stack || String(error));
      if (browser) await browser.close().catch(() => {});
      if (server) server.kill('SIGTERM');
      console.log(`${passed} passed, 1 failed`);
      process.exit(1);
    });
