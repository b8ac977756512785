// Shared by the end-to-end suites: the real `vicinity serve` (started on a free port, or on a
// given one to test reconnection), a small generated scene, headless Chromium from Debian driven
// by playwright-core (browser downloads are impossible here), and pixel helpers that read the
// viewer's canvas.
import { spawn, execFileSync } from 'node:child_process';
import { mkdirSync, mkdtempSync, rmSync } from 'node:fs';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { createInterface } from 'node:readline';
import { fileURLToPath } from 'node:url';

export const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '..', '..');
export const VICINITY = process.env.VICINITY_BIN ?? join(ROOT, 'build', 'release', 'bin', 'vicinity');
export const ARTIFACTS = join(ROOT, 'build', 'e2e-artifacts');
const CHROMIUM = process.env.CHROMIUM_BIN ?? '/usr/bin/chromium';
// playwright-core is a dependency of web/, not of this folder.
const { chromium } = createRequire(join(ROOT, 'web', 'package.json'))('playwright-core');

/** A temporary folder holding a generated fireball of about n particles (fireball.ply); remove() deletes it. */
export function makeScene(n = 20000) {
  const dir = mkdtempSync(join(tmpdir(), 'vicinity-e2e-'));
  const file = join(dir, 'fireball.ply');
  execFileSync(VICINITY, ['gen', 'fireball', '-n', String(n), '-o', file], { stdio: 'pipe' });
  return { dir, file, remove: () => rmSync(dir, { recursive: true, force: true }) };
}

const LISTENING = /^vicinity serve: listening on http:\/\/([^/]+):(\d+)\/$/;

/** `vicinity serve --scene FILE --listen HOST:PORT ...`, resolved once it prints its one line. */
export async function startServer(args, { port = 0 } = {}) {
  const proc = spawn(VICINITY, ['serve', ...args, '--listen', `127.0.0.1:${port}`, '--web', join(ROOT, 'web', 'dist')], {
    stdio: ['ignore', 'pipe', 'pipe'],
  });
  let stderr = '';
  proc.stderr.on('data', (d) => (stderr += d));
  const line = await new Promise((resolveLine, reject) => {
    const rl = createInterface({ input: proc.stdout });
    rl.once('line', resolveLine);
    proc.once('exit', (code) => reject(new Error(`vicinity serve exited ${code} before listening: ${stderr}`)));
  });
  const m = LISTENING.exec(line);
  if (!m) {
    proc.kill('SIGKILL');
    throw new Error(`vicinity serve printed ${JSON.stringify(line)}: ${stderr}`);
  }
  return {
    proc,
    port: Number(m[2]),
    url: `http://${m[1]}:${m[2]}/`,
    /** SIGTERM and the exit code (0 for a clean shutdown). */
    stop: () =>
      new Promise((resolveStop) => {
        if (proc.exitCode !== null) return resolveStop(proc.exitCode);
        proc.once('exit', (code) => resolveStop(code));
        proc.kill('SIGTERM');
      }),
  };
}

/** Headless Chromium with a 1280x720 page that records console errors and uncaught exceptions. */
export async function openBrowser() {
  const args = ['--headless=new', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'];
  // Chromium's sandbox needs user namespaces that a root process in a container may not have.
  if (process.getuid?.() === 0) args.push('--no-sandbox');
  const browser = await chromium.launch({ executablePath: CHROMIUM, headless: true, args });
  const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
  const problems = [];
  page.on('console', (msg) => {
    if (msg.type() === 'error') problems.push(`console.error: ${msg.text()} (${msg.location().url})`);
  });
  page.on('pageerror', (error) => problems.push(`uncaught: ${error.message}`));
  return { browser, page, problems };
}

export async function screenshot(page, name) {
  mkdirSync(ARTIFACTS, { recursive: true });
  await page.screenshot({ path: join(ARTIFACTS, `${name}.png`) });
}

/** Resolves when fn() (evaluated in the page) is truthy; fails after timeoutMs with what it saw. */
export async function waitFor(page, fn, arg, { timeoutMs = 30000, what = 'condition' } = {}) {
  try {
    await page.waitForFunction(fn, arg, { timeout: timeoutMs, polling: 50 });
  } catch (error) {
    const stats = await page.evaluate(() => JSON.stringify(window.__vicinity)).catch(() => '?');
    // A predicate that throws (a name the page does not have) fails here too: say which.
    const why = /Timeout/.test(error?.message ?? '') ? 'timed out' : `failed (${String(error?.message).split('\n')[0]})`;
    throw new Error(`${why} waiting for ${what}; viewer stats ${stats}`, { cause: error });
  }
}

/** The viewer's counters (window.__vicinity). */
/** Sets a lil-gui number controller (by its label) as a user typing a value would. */
export async function setControl(page, label, value) {
  const input = page.locator('.lil-gui .controller', { has: page.locator('.name', { hasText: new RegExp(`^${label}$`) }) }).locator('input');
  await input.fill(String(value));
  await input.press('Enter');
}

export const stats = (page) => page.evaluate(() => ({ ...window.__vicinity }));

/**
 * Waits until no frame, overlay or StepShown has arrived for quietMs (the server has nothing in
 * flight); the viewer's counters then.
 */
export async function settle(page, quietMs = 500) {
  let last = '';
  for (;;) {
    const s = await stats(page);
    const now = `${s.framesReceived}/${s.overlaysReceived}/${s.stepsShown?.length ?? 0}`;
    if (now === last) return s;
    last = now;
    await page.waitForTimeout(quietMs);
  }
}

/** Waits until a final (full-resolution, lossless) frame newer than `after` frames is drawn, and the view rests. */
export async function waitForFinalFrame(page, after = 0) {
  await waitFor(page, (n) => {
    const s = window.__vicinity;
    return s && s.framesDrawn > n && s.lastFrame && s.lastFrame.final;
  }, after, { what: `a final frame after ${after} drawn` });
}

/**
 * The frame canvas's pixels composited with the overlay canvas as shown (the overlay is black
 * with alpha = coverage): { width, height, data } with RGB, 3 bytes a pixel.
 */
export async function viewPixels(page) {
  const { width, height, base64 } = await page.evaluate(() => {
    const frame = document.querySelector('canvas.frame');
    const overlay = document.querySelector('canvas.overlay');
    const c = document.createElement('canvas');
    c.width = frame.width;
    c.height = frame.height;
    const g = c.getContext('2d');
    g.drawImage(frame, 0, 0);
    if (!overlay.hidden && overlay.width) g.drawImage(overlay, 0, 0, c.width, c.height);
    const px = g.getImageData(0, 0, c.width, c.height).data;
    const rgb = new Uint8Array((px.length / 4) * 3);
    for (let i = 0, j = 0; i < px.length; i += 4) {
      rgb[j++] = px[i];
      rgb[j++] = px[i + 1];
      rgb[j++] = px[i + 2];
    }
    // A base64 string crosses to Node far faster than a JSON array of millions of numbers.
    let binary = '';
    for (let i = 0; i < rgb.length; i += 0x8000) binary += String.fromCharCode(...rgb.subarray(i, i + 0x8000));
    return { width: c.width, height: c.height, base64: btoa(binary) };
  });
  return { width, height, data: new Uint8Array(Buffer.from(base64, 'base64')) };
}

/** Pixels of the region (fractions of the view) that differ from the corner pixel, the background. */
export function nonBackground(img, { x0 = 0, x1 = 1, y0 = 0, y1 = 1 } = {}) {
  const bg = [img.data[0], img.data[1], img.data[2]];
  let count = 0;
  let total = 0;
  for (let y = Math.floor(y0 * img.height); y < Math.floor(y1 * img.height); y++)
    for (let x = Math.floor(x0 * img.width); x < Math.floor(x1 * img.width); x++) {
      const i = (y * img.width + x) * 3;
      total++;
      if (Math.abs(img.data[i] - bg[0]) + Math.abs(img.data[i + 1] - bg[1]) + Math.abs(img.data[i + 2] - bg[2]) > 6) count++;
    }
  return count / Math.max(total, 1);
}

/** The fraction of pixels that differ between two images of one size. */
export function changed(a, b) {
  if (a.width !== b.width || a.height !== b.height) return 1;
  let n = 0;
  for (let i = 0; i < a.data.length; i += 3)
    if (Math.abs(a.data[i] - b.data[i]) + Math.abs(a.data[i + 1] - b.data[i + 1]) + Math.abs(a.data[i + 2] - b.data[i + 2]) > 6) n++;
  return n / (a.data.length / 3);
}
