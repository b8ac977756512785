// End to end through the REST API (proto/openapi.yaml): the bake panel submits a bake of the view's
// crop, its progress bar reaches done, "Use" switches the session to those textures and AO changes
// the picture; changing the crop then says the textures no longer match and offers a re-bake; the
// scene picker loads another file of the data directory and the view switches to it.
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { after, before, describe, test } from 'node:test';
import { execFileSync } from 'node:child_process';
import {
  VICINITY, changed, makeScene, nonBackground, openBrowser, screenshot, startServer, stats, viewPixels, waitFor, waitForFinalFrame,
} from './support.mjs';

async function setInput(locator, value) {
  await locator.fill(String(value));
  await locator.press('Enter');
}

describe('bakes and scenes over REST', () => {
  let scene, server, browser, page, problems;

  before(async () => {
    scene = makeScene(20000);
    execFileSync(VICINITY, ['gen', 'cylinder', '-n', '8000', '-o', join(scene.dir, 'cylinder.ply')], { stdio: 'pipe' });
    // Without live AO: these tests are about bake jobs (live.test.mjs has the live bake).
    server = await startServer(['--scene', scene.file, '--data', scene.dir, '--state-dir', join(scene.dir, 'state'), '--live-ao', 'off']);
    ({ browser, page, problems } = await openBrowser());
    await page.goto(server.url);
    await waitForFinalFrame(page);
  });

  after(async () => {
    await browser?.close();
    await server?.stop();
    scene?.remove();
  });

  test('a bake submitted from the panel reaches done, and using it changes the shading', async () => {
    const panel = page.locator('.bakes');
    // Small enough to finish in seconds on 2 cores, large enough to show progress on the way.
    await setInput(panel.locator('input[name="resolution"]'), 8);
    await setInput(panel.locator('input[name="samples"]'), 24);
    await panel.locator('button.submit').click();
    const job = panel.locator('li.job').first();
    await job.waitFor({ timeout: 10000 });
    const id = await job.getAttribute('data-id');
    await screenshot(page, 'rest-1-bake-submitted');
    await waitFor(page, (bakeId) => document.querySelector(`li.job[data-id="${bakeId}"]`)?.dataset.state === 'done', id,
      { what: 'the bake to finish', timeoutMs: 120000 });
    assert.equal(await job.locator('progress').getAttribute('value'), '100');
    await screenshot(page, 'rest-2-bake-done');

    await waitForFinalFrame(page);
    const before = await viewPixels(page);
    const { framesDrawn } = await stats(page);
    await job.locator('button.use').click();
    await waitFor(page, (bakeId) => window.__vicinity.textures?.bakeId === bakeId, id, { what: 'the textures in use' });
    await waitForFinalFrame(page, framesDrawn);
    const after = await viewPixels(page);
    const shaded = changed(before, after);
    assert.ok(shaded > 0.05, `AO with the baked textures changed ${(shaded * 100).toFixed(1)}% of the pixels`);
    assert.equal(await page.locator('.lil-gui .controller', { hasText: 'AO (vicinity shading)' }).locator('input').isChecked(), true);
    assert.equal(await job.locator('button.use').textContent(), 'In use');
    await screenshot(page, 'rest-3-ao-on');
    assert.deepEqual(problems, []);
  });

  test('a crop other than the textures\' says so and offers a re-bake', async () => {
    const z = page.locator('.lil-gui .controller', { has: page.locator('.name', { hasText: /^z max$/ }) }).locator('input');
    await setInput(z, 0);
    const notice = page.locator('.bakes .notice');
    await notice.waitFor({ state: 'visible', timeout: 5000 });
    assert.match(await notice.textContent(), /baked for crop “all”; this view's crop is “box .*”/);
    const jobs = await page.locator('.bakes li.job').count();
    await notice.locator('button.rebake').click();
    await waitFor(page, (n) => document.querySelectorAll('.bakes li.job').length > n, jobs, { what: 'the re-bake job' });
    const crop = await page.locator('.bakes li.job').first().locator('.crop').textContent();
    assert.equal(crop, 'this crop');
    await screenshot(page, 'rest-4-rebake');
    assert.deepEqual(problems, []);
  });

  test('the scene picker loads another file of the data directory and shows it', async () => {
    const folder = page.locator('.lil-gui .title', { hasText: /^Scenes$/ });
    await folder.click();
    const entry = page.locator('.scenes button', { hasText: 'cylinder.ply' });
    await entry.waitFor({ timeout: 10000 });
    await waitForFinalFrame(page);
    const before = await viewPixels(page);
    const { framesDrawn } = await stats(page);
    await entry.click();
    await waitFor(page, () => window.__vicinity.sceneId === 'cylinder', undefined, { what: 'the cylinder scene' });
    await waitForFinalFrame(page, framesDrawn);
    const after = await viewPixels(page);
    assert.ok(nonBackground(after) > 0.02, 'the new scene is drawn');
    assert.ok(changed(before, after) > 0.05, 'and it is another picture');
    assert.equal(await page.locator('.scenes li.current button').textContent(), 'cylinder');
    await screenshot(page, 'rest-5-scene-switched');
    assert.deepEqual(problems, []);
  });
});
