// End to end: the built viewer (web/dist) in headless Chromium against the real `vicinity serve`
// on a generated 20k-particle fireball. Every assertion reads real pixels of the page's canvases
// or the viewer's own counters (window.__vicinity); nothing of the server is mocked.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { after, before, describe, test } from 'node:test';
import {
  ARTIFACTS, VICINITY, changed, makeScene, nonBackground, openBrowser, screenshot, setControl, settle, startServer, stats, viewPixels,
  waitFor, waitForFinalFrame,
} from './support.mjs';

/** The overlay canvas's alpha channel (the edge coverage as drawn). */
const overlayAlpha = async (page) => {
  const base64 = await page.evaluate(() => {
    const c = document.querySelector('canvas.overlay');
    const a = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let binary = '';
    for (let i = 3; i < a.length; i += 4) binary += String.fromCharCode(a[i]);
    return btoa(binary);
  });
  return new Uint8Array(Buffer.from(base64, 'base64'));
};

describe('viewer against vicinity serve', () => {
  let scene, server, browser, page, problems;

  before(async () => {
    scene = makeScene(20000);
    // Without live AO, so frames come only when the view changes (live.test.mjs has the live bake).
    server = await startServer(['--scene', scene.file, '--live-ao', 'off']);
    ({ browser, page, problems } = await openBrowser());
  });

  after(async () => {
    await browser?.close();
    await server?.stop();
    scene?.remove();
  });

  test('the page loads, goes live and shows a non-blank frame with no console errors', async () => {
    await page.goto(server.url);
    await waitFor(page, () => window.__vicinity?.status === 'live', undefined, { what: 'live' });
    await waitForFinalFrame(page);
    const img = await viewPixels(page);
    const view = await page.locator('.view').boundingBox();
    assert.equal(img.width, Math.floor(view.width), 'frames are rendered at the view\'s size');
    assert.equal(img.height, 720);
    const covered = nonBackground(img);
    assert.ok(covered > 0.05 && covered < 0.9, `particles cover ${(covered * 100).toFixed(1)}% of the view`);
    assert.match(await page.locator('.status').textContent(), /live/);
    await screenshot(page, '1-loaded');
    assert.deepEqual(problems, []);
  });

  test('dragging orbits the view (pixels change) and the HUD shows the latency', async () => {
    await settle(page);
    const before = await viewPixels(page);
    const { framesDrawn } = await stats(page);
    const box = await page.locator('canvas.frame').boundingBox();
    const [x, y] = [box.x + box.width / 2, box.y + box.height / 2];
    await page.mouse.move(x, y);
    await page.mouse.down();
    for (let i = 1; i <= 10; i++) await page.mouse.move(x + i * 20, y + i * 8);
    await page.mouse.up();
    await waitForFinalFrame(page, framesDrawn);
    const after = await viewPixels(page);
    const moved = changed(before, after);
    assert.ok(moved > 0.05, `${(moved * 100).toFixed(1)}% of the pixels changed`);
    const s = await stats(page);
    assert.ok(s.latencyMs > 0 && s.latencyMs < 10000, `latency ${s.latencyMs} ms`);
    assert.match(await page.locator('.hud').textContent(), /latency\s+\d+ ms/);
    await screenshot(page, '2-orbited');
    assert.deepEqual(problems, []);
  });

  test('the edge threshold slider changes the overlay without a new frame', async () => {
    const s0 = await settle(page);
    const before = await overlayAlpha(page);
    assert.ok(before.some((a) => a > 0), 'edges are on by default and drawn');
    await setControl(page, 'threshold', 0.3);
    await waitFor(page, (n) => window.__vicinity.overlaysDrawn > n, s0.overlaysDrawn, { what: 'a new overlay' });
    const s1 = await settle(page);
    assert.equal(s1.framesReceived, s0.framesReceived, 'no frame was sent for a threshold change');
    const after = await overlayAlpha(page);
    const edgePixels = (a) => a.filter((v) => v > 0).length;
    assert.ok(edgePixels(after) > edgePixels(before) * 1.2, `a lower threshold draws more edges: ${edgePixels(before)} -> ${edgePixels(after)}`);
    await screenshot(page, '3-threshold');
    // Edges off is client side: the layer disappears at once, before any server reply.
    await page.keyboard.press('e');
    assert.equal(await page.locator('canvas.overlay').isHidden(), true);
    await page.keyboard.press('e');
    assert.equal(await page.locator('canvas.overlay').isVisible(), true);
    assert.deepEqual(problems, []);
  });

  test('a box crop removes the particles where the projection of the cut predicts', async () => {
    await page.keyboard.press('r'); // the default view
    await settle(page);
    const { camera, bounds, framesDrawn } = await stats(page);
    const { width, height } = await page.evaluate(() => {
      const c = document.querySelector('canvas.frame');
      return { width: c.width, height: c.height };
    });
    // Cut at the middle of the world axis most nearly along the screen's right, keeping the lower
    // half. Every kept sphere lies in the half box [min, mid + margin] (centres up to mid, plus a
    // radius); projecting its corners with the pinhole camera bounds the kept particles' screen
    // columns, and every column beyond is predicted to become background.
    const sub = (a, b) => a.map((v, i) => v - b[i]);
    const dot = (a, b) => a.reduce((s, v, i) => s + v * b[i], 0);
    const unit = (a) => a.map((v) => v / Math.hypot(...a));
    const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    const forward = unit(sub(camera.target, camera.eye));
    const right = unit(cross(forward, camera.up));
    const axis = [0, 1, 2].reduce((best, i) => (Math.abs(right[i]) > Math.abs(right[best]) ? i : best), 0);
    const mid = (bounds.min[axis] + bounds.max[axis]) / 2;
    const margin = 0.03 * (bounds.max[axis] - bounds.min[axis]);
    const focal = height / 2 / Math.tan((camera.fovDeg * Math.PI) / 360);
    const columns = [];
    for (let corner = 0; corner < 8; corner++) {
      const p = [0, 1, 2].map((i) => (corner >> i) & 1 ? bounds.max[i] : bounds.min[i]);
      p[axis] = Math.min(p[axis], mid + margin);
      const d = sub(p, camera.eye);
      columns.push(width / 2 + (dot(d, right) / dot(d, forward)) * focal);
    }
    // +axis points right on screen: the right part empties; else the left part.
    const edge = right[axis] > 0 ? Math.max(...columns) : Math.min(...columns);
    const empty = right[axis] > 0 ? { x0: Math.ceil(edge + 2) / width, x1: 1 } : { x0: 0, x1: Math.floor(edge - 2) / width };
    assert.ok(empty.x1 - empty.x0 > 0.1, `the predicted empty region is ${((empty.x1 - empty.x0) * 100).toFixed(1)}% of the view`);
    const before = await viewPixels(page);
    assert.ok(nonBackground(before, empty) > 0.01, 'the region has particles before the crop');
    await setControl(page, `${'xyz'[axis]} max`, mid);
    await waitForFinalFrame(page, framesDrawn);
    await settle(page);
    const after = await viewPixels(page);
    const left = nonBackground(after, empty);
    assert.ok(left < 0.001, `the cut-away region is background (${(left * 100).toFixed(2)}% covered)`);
    const kept = right[axis] > 0 ? { x0: 0, x1: empty.x0 } : { x0: empty.x1, x1: 1 };
    assert.ok(nonBackground(after, kept) > 0.05, 'the rest keeps its particles');
    await screenshot(page, '4-cropped');
    const { framesDrawn: n } = await stats(page);
    await page.locator('.lil-gui button', { hasText: 'Reset crop' }).click();
    await waitForFinalFrame(page, n);
    assert.deepEqual(problems, []);
  });

  test('a snapshot downloads the view as a PNG', async () => {
    const download = page.waitForEvent('download');
    await page.keyboard.press('p');
    const file = await download;
    assert.match(file.suggestedFilename(), /^vicinity-.*\.png$/);
    const stream = await file.createReadStream();
    const chunks = [];
    for await (const c of stream) chunks.push(c);
    const png = Buffer.concat(chunks);
    assert.deepEqual([...png.subarray(1, 4)], [...Buffer.from('PNG')]);
    const { width, height } = await page.evaluate(() => {
      const c = document.querySelector('canvas.frame');
      return { width: c.width, height: c.height };
    });
    assert.equal(png.readUInt32BE(16), width);
    assert.equal(png.readUInt32BE(20), height);
  });

  test('an EXR snapshot downloads the server\'s full-resolution render with depth', async () => {
    const download = page.waitForEvent('download');
    await page.keyboard.press('x');
    const file = await download;
    assert.match(file.suggestedFilename(), /^vicinity-.*\.exr$/);
    mkdirSync(ARTIFACTS, { recursive: true });
    const path = join(ARTIFACTS, 'snapshot.exr');
    await file.saveAs(path);
    // A stock reader (exrheader, Debian's openexr) opens it: the view's size, linear colour and depth.
    const header = execFileSync('exrheader', [path], { encoding: 'utf8' });
    const { width, height } = await page.evaluate(() => {
      const c = document.querySelector('canvas.frame');
      return { width: c.width, height: c.height };
    });
    assert.match(header, new RegExp(`dataWindow \\(type box2i\\): \\(0 0\\) - \\(${width - 1} ${height - 1}\\)`));
    for (const channel of ['R', 'G', 'B', 'Z']) assert.match(header, new RegExp(`\\n\\s+${channel}, 32-bit floating-point`));
    assert.equal((await stats(page)).snapshots.length, 1);
  });

  test('view presets look along an axis and the chosen up axis stands the scene up, also after a reload', async () => {
    await settle(page);
    const views = page.locator('.lil-gui .title', { hasText: /^View$/ });
    if (await page.locator('.lil-gui button', { hasText: 'View from +Z (3)' }).isHidden()) await views.click();
    let { framesDrawn } = await stats(page);
    await page.locator('.lil-gui button', { hasText: 'View from +Z (3)' }).click();
    await waitForFinalFrame(page, framesDrawn);
    let { camera } = await stats(page);
    const dir = camera.eye.map((v, i) => v - camera.target[i]);
    assert.ok(dir[2] > 0 && Math.abs(dir[0]) < 1e-9 && Math.abs(dir[1]) < 1e-9, `the eye is straight above: ${dir}`);
    // Up +y: the scene turns so that y points up the screen (an MPM run with gravity along -y).
    ({ framesDrawn } = await stats(page));
    await page.locator('.lil-gui .controller', { hasText: 'up axis' }).locator('select').selectOption('+y');
    await page.locator('.lil-gui button', { hasText: 'View from +X (1)' }).click();
    await waitForFinalFrame(page, framesDrawn);
    ({ camera } = await stats(page));
    assert.deepEqual(camera.up.map((v) => Math.round(v * 1e9) / 1e9), [0, 1, 0]);
    // The choice outlives a reload: the default view comes back with y up.
    await page.reload();
    await waitForFinalFrame(page);
    ({ camera } = await stats(page));
    assert.ok(camera.up[1] > 0.5, `after a reload up is ${camera.up}`);
    assert.equal(await page.locator('.lil-gui .controller', { hasText: 'up axis' }).locator('select').inputValue(), '+y');
    await page.evaluate(() => localStorage.removeItem('vicinity.upAxis'));
    await page.reload();
    await waitForFinalFrame(page);
    assert.deepEqual(problems, []);
  });

  test('stopping the server shows "server gone"; restarting it on the same port goes live again', async () => {
    const port = server.port;
    assert.equal(await server.stop(), 0);
    server = null;
    await waitFor(page, () => window.__vicinity.status === 'gone', undefined, { what: 'server gone', timeoutMs: 10000 });
    assert.match(await page.locator('.status').textContent(), /server gone/);
    await screenshot(page, '5-server-gone');
    const { framesDrawn } = await stats(page);
    server = await startServer(['--scene', scene.file, '--live-ao', 'off'], { port });
    await waitFor(page, () => window.__vicinity.status === 'live', undefined, { what: 'live again', timeoutMs: 15000 });
    await waitForFinalFrame(page, framesDrawn);
    assert.ok(nonBackground(await viewPixels(page)) > 0.05, 'a frame of the scene again');
    await screenshot(page, '6-reconnected');
    // The browser reports each refused reconnection attempt as a console error; nothing else may appear.
    assert.deepEqual(problems.filter((p) => !/WebSocket connection to .* failed/.test(p)), []);
  });
});

describe('viewer with the scene\'s own baked textures (--crop-box, --textures)', () => {
  let scene, server, browser, page, problems;

  before(async () => {
    scene = makeScene(20000);
    const crop = ['--crop-box', '-1,-1,-1,1,1,0.1'];
    const textures = join(scene.dir, 'cut-ao.exr');
    execFileSync(VICINITY, ['bake', scene.file, ...crop, '--resolution', '4', '--samples', '8', '-o', textures], { stdio: 'pipe' });
    server = await startServer(['--scene', scene.file, ...crop, '--textures', textures, '--live-ao', 'off']);
    ({ browser, page, problems } = await openBrowser());
  });

  after(async () => {
    await browser?.close();
    await server?.stop();
    scene?.remove();
  });

  test('the session keeps the textures\' crop, so AO applies without a mismatch', async () => {
    await page.goto(server.url);
    await waitForFinalFrame(page);
    const s = await stats(page);
    // The client rebuilt the crop from Welcome.textures.crop and sent it back; the server's
    // canonical text for it must be the textures' own, or it would answer "ao unavailable".
    assert.equal(s.textures.crop, 'box -1,-1,-1..1,1,0.10000000000000001');
    // AO is on by default where textures apply: the view is shaded as it opens.
    const ao = page.locator('.lil-gui .controller', { hasText: 'AO (vicinity shading)' }).locator('input');
    assert.equal(await ao.isChecked(), true, 'AO is on by default');
    assert.equal((await stats(page)).ao.kind, 'baked');
    await settle(page);
    const shaded = await viewPixels(page);
    let { framesDrawn } = await stats(page);
    await ao.uncheck();
    await waitForFinalFrame(page, framesDrawn);
    await settle(page);
    const before = await viewPixels(page);
    assert.ok(changed(before, shaded) > 0.05, 'turning AO off changes the shading');
    ({ framesDrawn } = await stats(page));
    await ao.check();
    await waitForFinalFrame(page, framesDrawn);
    await settle(page);
    assert.ok(changed(before, await viewPixels(page)) > 0.05, 'AO changes the shading');
    assert.equal(await page.locator('.bakes .notice').isHidden(), true, 'no crop mismatch is reported');
    assert.equal(await page.locator('.notice-bar').isHidden(), true, 'the server sent no "ao unavailable" status');
    await screenshot(page, '7-own-textures-ao');
    assert.deepEqual(problems, []);
  });

  test('?codec=jpeg: drafts while dragging are JPEG (decoded by the browser), the rested view lossless; STILL sends no drafts', async () => {
    await page.goto(`${server.url}?codec=jpeg`);
    await waitForFinalFrame(page);
    const box = await page.locator('canvas.frame').boundingBox();
    const [x, y] = [box.x + box.width / 2, box.y + box.height / 2];
    await page.mouse.move(x, y);
    await page.mouse.down();
    for (let i = 1; i <= 30 && (await stats(page)).codecs.jpeg === 0; i++) {
      await page.mouse.move(x + i * 6, y);
      await page.waitForTimeout(40);
    }
    await page.mouse.up();
    const { codecs } = await stats(page);
    assert.ok(codecs.jpeg > 0, `JPEG drafts drawn while moving (${JSON.stringify(codecs)})`);
    // The view rests: the last frame drawn becomes the lossless refinement (it may already be).
    await waitFor(page, () => window.__vicinity.lastFrame.final, undefined, { what: 'the refined frame' });
    const s = await stats(page);
    assert.equal(s.lastFrame.reduce, 1);
    assert.ok(s.codecs.zstd > 0);
    assert.ok(nonBackground(await viewPixels(page)) > 0.05, 'the refined frame shows the scene');

    // "lossless while moving" (Quality STILL): no drafts at all while dragging.
    await page.locator('.lil-gui .controller', { hasText: 'lossless while moving' }).locator('input').check();
    await settle(page);
    const { codecs: before, framesDrawn } = await stats(page);
    await page.mouse.move(x, y);
    await page.mouse.down();
    for (let i = 1; i <= 10; i++) await page.mouse.move(x - i * 10, y);
    await page.mouse.up();
    await waitForFinalFrame(page, framesDrawn);
    await settle(page);
    const still = await stats(page);
    assert.equal(still.codecs.jpeg, before.jpeg, 'no JPEG draft');
    assert.ok(still.codecs.zstd > before.zstd, 'new lossless frames while moving');
    assert.deepEqual(problems, []);
  });
});
