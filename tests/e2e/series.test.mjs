// End to end: the viewer's timeline for a series of timesteps, in headless Chromium against the
// real `vicinity serve` on a series made by the real CLI (`vicinity gen cylinder --steps 6`, a
// swirl that moves every particle between steps). The timeline's state is read from the
// viewer's counters (window.__vicinity.series, .stepsShown, .lastFrame.step) and the pixels from
// its canvas; nothing of the server is mocked.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { appendFileSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { after, before, describe, test } from 'node:test';
import {
  VICINITY, changed, nonBackground, openBrowser, screenshot, setControl, settle, startServer, stats, viewPixels, waitFor,
} from './support.mjs';

const STEPS = 6;
const COUNT = 3072; // gen cylinder -n 3000 fills whole rings

/** A temporary folder with `run.lammpstrj`, a generated series of `steps` steps of about n particles. */
function makeSeries(steps, n = 3000) {
  const dir = mkdtempSync(join(tmpdir(), 'vicinity-e2e-series-'));
  const file = join(dir, 'run.lammpstrj');
  execFileSync(VICINITY, ['gen', 'cylinder', '-n', String(n), '--steps', String(steps), '-o', file], { stdio: 'pipe' });
  return { dir, file, remove: () => rmSync(dir, { recursive: true, force: true }) };
}

/** Waits until a final frame of `step` is drawn (Frame.step, the step the server says it shows). */
async function waitForStepFrame(page, step, what = `a final frame of step ${step}`) {
  await waitFor(page, (k) => {
    const s = window.__vicinity;
    return s?.lastFrame?.step === k && s.lastFrame.final && s.series?.confirmed === k;
  }, step, { what });
}

describe('the timeline of a series', () => {
  let series, server, browser, page, problems;

  before(async () => {
    series = makeSeries(STEPS);
    // Without live AO: frames come only when something changes, and no step has baked AO.
    server = await startServer(['--scene', series.file, '--live-ao', 'off', '--state-dir', join(series.dir, 'state')]);
    ({ browser, page, problems } = await openBrowser());
  });

  after(async () => {
    await browser?.close();
    await server?.stop();
    series?.remove();
  });

  test('the timeline appears with the series\' steps, and says the step has no baked AO', async () => {
    await page.goto(server.url);
    await waitForStepFrame(page, 0);
    const timeline = page.locator('.timeline');
    assert.equal(await timeline.isVisible(), true);
    const s = await stats(page);
    assert.equal(s.series.steps, STEPS);
    assert.equal(s.series.requested, 0);
    assert.equal(await timeline.locator('.step-slider').getAttribute('max'), String(STEPS - 1));
    // gen writes timestep 100 per step.
    assert.equal(await timeline.locator('.step-label').textContent(), `step 0 (0–${STEPS - 1}) · timestep 0`);
    assert.equal(await timeline.locator('.follow-newest').isHidden(), true, 'follow newest is for serve --follow only');
    assert.equal(await timeline.locator('.step-note').textContent(), 'no baked AO for step 0');
    assert.ok(nonBackground(await viewPixels(page)) > 0.05, 'the first step is drawn');
    // The scene picker lists the series as one scene (REST's entry for it), the current one.
    await waitFor(page, () => document.querySelector('.scenes li.current .detail')?.textContent.includes('steps'), undefined,
      { what: 'the series in the scene picker' });
    assert.equal(await page.locator('.scenes li.current button').textContent(), 'run');
    assert.equal(await page.locator('.scenes li.current .detail').textContent(), `${COUNT.toLocaleString('en')} particles, ${STEPS} steps`);
    assert.equal(await page.locator('.scenes li button', { hasText: /^run@/ }).count(), 0, 'its steps are the timeline\'s, not rows');
    await screenshot(page, 'series-1-loaded');
    assert.deepEqual(problems, []);
  });

  test('stepping forward shows the next step: Frame.step, the label and the pixels change, the camera stays', async () => {
    const s0 = await settle(page);
    const before = await viewPixels(page);
    await page.locator('.timeline button.forward').click();
    await waitForStepFrame(page, 1);
    const s1 = await settle(page);
    assert.deepEqual(s1.stepsShown.slice(s0.stepsShown.length), [1]);
    assert.equal(await page.locator('.timeline .step-label').textContent(), `step 1 (0–${STEPS - 1}) · timestep 100`);
    assert.deepEqual(s1.camera, s0.camera, 'no camera was sent: the view is kept across steps');
    // The swirl moves every particle by about a fifth of its radius: the spheres' rims move.
    const after = await viewPixels(page);
    const moved = changed(before, after) / nonBackground(before);
    assert.ok(moved > 0.02, `${(moved * 100).toFixed(1)}% of the particles' pixels changed`);
    assert.ok(nonBackground(after) > 0.05, 'the step is drawn');
    await screenshot(page, 'series-2-step-1');
    assert.deepEqual(problems, []);
  });

  test('play advances step by step, each step\'s frame before the next (flow control), and loops', async () => {
    const s0 = await settle(page);
    // The top speed: the render of each step is slower than 1/30 s on 2 cores, so play has to
    // wait for each frame; without flow control requests would replace each other and skip steps.
    await page.locator('.timeline .speed').fill('30');
    await page.locator('.timeline .speed').press('Enter');
    assert.equal((await stats(page)).series.stepsPerSecond, 30);
    await page.locator('.timeline button.play').click();
    // Through the end and around: from step 1 to 5, then 0 and on.
    await waitFor(page, ({ n, steps }) => {
      const shown = window.__vicinity.stepsShown.slice(n);
      return shown.includes(0) && shown.length >= steps + 1;
    }, { n: s0.stepsShown.length, steps: STEPS }, { what: 'play around the loop', timeoutMs: 60000 });
    await page.locator('.timeline button.play').click(); // pause
    const s1 = await settle(page);
    assert.equal(s1.series.playing, false);
    const played = [1, ...s1.stepsShown.slice(s0.stepsShown.length)];
    for (let i = 1; i < played.length; i++)
      assert.equal(played[i], (played[i - 1] + 1) % STEPS, `play showed every step in order: ${played}`);
    assert.equal(s1.lastFrame.step, s1.series.confirmed, 'the last frame shows the step the server shows');
    assert.deepEqual(problems, []);
  });

  test('without loop, play stops at the last step', async () => {
    await page.locator('.timeline .loop').uncheck();
    const s0 = await settle(page);
    await page.locator('.timeline button.play').click();
    await waitFor(page, () => window.__vicinity.series.playing === false, undefined, { what: 'play to stop', timeoutMs: 60000 });
    await waitForStepFrame(page, STEPS - 1);
    const s1 = await settle(page);
    assert.equal(s1.series.requested, STEPS - 1);
    const played = s1.stepsShown.slice(s0.stepsShown.length);
    assert.equal(played.at(-1), STEPS - 1);
    assert.ok(!played.includes(0) || played[0] === 0, `no wrap-around: ${played}`);
    assert.equal(await page.locator('.timeline button.play').textContent(), '▶');
    await page.locator('.timeline .loop').check();
    assert.deepEqual(problems, []);
  });

  test('keyboard shortcuts step, jump to the ends and play', async () => {
    // Out of the buttons: Space on a focused button is that button's click.
    await page.evaluate(() => document.activeElement?.blur());
    await page.keyboard.press('Home');
    await waitForStepFrame(page, 0);
    await page.keyboard.press('ArrowRight');
    await waitForStepFrame(page, 1);
    await page.keyboard.press('.');
    await waitForStepFrame(page, 2);
    await page.keyboard.press(',');
    await waitForStepFrame(page, 1);
    await page.keyboard.press('End');
    await waitForStepFrame(page, STEPS - 1);
    await page.keyboard.press('ArrowLeft');
    await waitForStepFrame(page, STEPS - 2);
    const s0 = await settle(page);
    await page.keyboard.press(' ');
    await waitFor(page, (n) => window.__vicinity.stepsShown.length >= n + 2, s0.stepsShown.length, { what: 'Space to play' });
    await page.keyboard.press(' ');
    const s1 = await settle(page);
    assert.equal(s1.series.playing, false);
    // Shift + arrows still pan: the camera moves, the step stays.
    await page.keyboard.press('Shift+ArrowLeft');
    await waitFor(page, (cam) => JSON.stringify(window.__vicinity.camera) !== cam, JSON.stringify(s1.camera), { what: 'a pan' });
    const s2 = await settle(page);
    assert.equal(s2.series.requested, s1.series.requested);
    assert.deepEqual(problems, []);
  });

  test('colour range: per step follows the step\'s range, fixed keeps the edited range over the series', async () => {
    const folder = page.locator('.lil-gui').filter({ has: page.locator(':scope > .title', { hasText: /^Shading$/ }) });
    const field = (name) => folder.locator('.controller', { has: page.locator('.name', { hasText: new RegExp(`^${name}$`) }) });
    if (await field('colour range').isHidden()) await folder.locator(':scope > .title').click();
    await field('attribute').locator('select').selectOption('height');
    const s0 = await settle(page);
    // Per step (the default): the range fields show the step's own range of height, read-only.
    assert.equal(await field('colour range').locator('select').inputValue(), 'per step');
    const perStepHi = Number(await field('range hi').locator('input').inputValue());
    assert.ok(Math.abs(perStepHi - 0.9596) < 1e-3, `the step's height range ends at ${perStepHi}`);
    // Fixed over the series: the range showing is kept and can be edited; it holds across steps.
    await field('colour range').locator('select').selectOption({ label: 'fixed over the series' });
    await setControl(page, 'range hi', 0.5);
    await waitFor(page, (n) => window.__vicinity.framesDrawn > n, s0.framesDrawn, { what: 'the frame of the fixed range' });
    await settle(page);
    const fixedPixels = await viewPixels(page);
    await page.evaluate(() => document.activeElement?.blur());
    const step = (await stats(page)).series.requested;
    const next = (step + 1) % STEPS;
    await page.keyboard.press(next === 0 ? 'Home' : 'ArrowRight');
    await waitForStepFrame(page, next);
    await settle(page);
    assert.equal(Number(await field('range hi').locator('input').inputValue()), 0.5, 'the fixed range holds over the series');
    // Back to per step: the step's range again, and the picture with it.
    const s1 = await settle(page);
    await field('colour range').locator('select').selectOption({ label: 'per step' });
    await waitFor(page, (n) => window.__vicinity.framesDrawn > n, s1.framesDrawn, { what: 'the frame of the step\'s range' });
    await settle(page);
    assert.ok(Math.abs(Number(await field('range hi').locator('input').inputValue()) - 0.9596) < 1e-3);
    assert.ok(changed(fixedPixels, await viewPixels(page)) > 0.01, 'the colours follow the range');
    await screenshot(page, 'series-3-colour-range');
    assert.deepEqual(problems, []);
  });

  test('a restarted server shows the step that was on screen: the viewer asks for it again', async () => {
    await page.evaluate(() => document.activeElement?.blur());
    await page.keyboard.press('Home');
    await waitForStepFrame(page, 0);
    await page.keyboard.press('ArrowRight');
    await page.keyboard.press('ArrowRight');
    await waitForStepFrame(page, 2);
    const { camera, selectStepsSent } = await settle(page);
    const port = server.port;
    assert.equal(await server.stop(), 0);
    server = null;
    await waitFor(page, () => window.__vicinity.status === 'gone', undefined, { what: 'server gone', timeoutMs: 10000 });
    server = await startServer(['--scene', series.file, '--live-ao', 'off', '--state-dir', join(series.dir, 'state')], { port });
    await waitFor(page, () => window.__vicinity.status === 'live', undefined, { what: 'live again', timeoutMs: 15000 });
    // The new session starts on the series' first step; the viewer selects step 2 again.
    await waitForStepFrame(page, 2, 'step 2 again after the restart');
    const s = await settle(page);
    assert.equal(s.series.requested, 2);
    assert.equal(s.selectStepsSent, selectStepsSent + 1, 'one SelectStep, for step 2, to the new session');
    assert.equal(s.stepsShown.at(-1), 2);
    assert.deepEqual(s.camera, camera, 'the same view');
    assert.deepEqual(problems.filter((p) => !/WebSocket connection to .* failed/.test(p)), []);
  });
});

describe('follow newest (serve --follow)', () => {
  let series, server, browser, page, problems;

  before(async () => {
    // Six steps of a seven-step series now; the seventh is appended as a running simulation would.
    series = makeSeries(STEPS + 1);
    const whole = readFileSync(series.file, 'utf8');
    const cut = whole.lastIndexOf('ITEM: TIMESTEP');
    series.rest = whole.slice(cut);
    writeFileSync(series.file, whole.slice(0, cut));
    server = await startServer(['--scene', series.file, '--live-ao', 'off', '--state-dir', join(series.dir, 'state'), '--follow']);
    ({ browser, page, problems } = await openBrowser());
  });

  after(async () => {
    await browser?.close();
    await server?.stop();
    series?.remove();
  });

  test('an appended step grows the timeline, and follow newest jumps to it', async () => {
    await page.goto(server.url);
    await waitFor(page, () => window.__vicinity?.series?.steps > 0, undefined, { what: 'the series' });
    const follow = page.locator('.timeline .follow-newest');
    assert.equal(await follow.isVisible(), true);
    await follow.locator('input').check();
    await waitForStepFrame(page, STEPS - 1);
    appendFileSync(series.file, series.rest);
    await waitFor(page, (n) => window.__vicinity.series.steps === n, STEPS + 1, { what: 'the appended step', timeoutMs: 30000 });
    await waitForStepFrame(page, STEPS);
    assert.equal((await stats(page)).series.follow, true);
    assert.equal(await page.locator('.timeline .step-slider').getAttribute('max'), String(STEPS));
    // Picking another step leaves follow mode.
    await page.locator('.timeline button.first').click();
    await waitForStepFrame(page, 0);
    assert.equal((await stats(page)).series.follow, false);
    assert.deepEqual(problems, []);
  });
});
