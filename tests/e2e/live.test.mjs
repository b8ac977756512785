// End to end: live AO in the viewer. The demo's situation, a user who crops a scene that has no
// textures for that crop: the server bakes the crop's vicinity shading while the user looks, the
// view sharpens as it goes and the HUD counts up to 100%, with no button pressed; the Bakes panel
// shows the live bake beside the jobs, and once it converged it is a done job of this crop.
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { after, before, describe, test } from 'node:test';
import {
  changed, makeScene, nonBackground, openBrowser, screenshot, startServer, stats, viewPixels, waitFor, waitForFinalFrame,
} from './support.mjs';

async function setControl(page, label, value) {
  const input = page.locator('.lil-gui .controller', { has: page.locator('.name', { hasText: new RegExp(`^${label}$`) }) }).locator('input');
  await input.fill(String(value));
  await input.press('Enter');
}

describe('live AO: cropping shows vicinity shading converge', () => {
  let scene, server, browser, page, problems;

  before(async () => {
    scene = makeScene(20000);
    // Small live textures (8x8, 9 rays), so a crop converges in seconds on 2 cores.
    server = await startServer(['--scene', scene.file, '--state-dir', join(scene.dir, 'state'),
      '--live-ao-resolution', '8', '--live-ao-samples', '9']);
    ({ browser, page, problems } = await openBrowser());
  });

  after(async () => {
    await browser?.close();
    await server?.stop();
    scene?.remove();
  });

  test('a crop gets AO without a button: the HUD counts to 100% and the bake becomes a done job', async () => {
    await page.goto(server.url);
    await waitForFinalFrame(page);
    const ao = page.locator('.lil-gui .controller', { hasText: 'AO (vicinity shading)' }).locator('input');
    assert.equal(await ao.isChecked(), true, 'AO is on for a new user');
    // Cut the ball in half along z, as the demo's cut-away.
    const { bounds, framesDrawn } = await stats(page);
    const mid = (bounds.min[2] + bounds.max[2]) / 2;
    await setControl(page, 'z max', mid);
    await waitFor(page, () => window.__vicinity.ao?.kind === 'live', undefined, { what: 'the live bake of the crop' });
    // The first frames show the live bake under way, then every visible particle converged.
    const seen = new Set();
    const deadline = Date.now() + 120000;
    for (;;) {
      const s = await stats(page);
      if (s.ao?.kind === 'live') seen.add(s.ao.state);
      if (s.ao?.kind === 'live' && s.ao.state === 'converged') break;
      assert.ok(Date.now() < deadline, `the live bake did not converge: ${JSON.stringify(s.ao)}`);
      await page.waitForTimeout(50);
    }
    await waitForFinalFrame(page, framesDrawn);
    const hud = await page.locator('.hud').textContent();
    assert.match(hud, /ao\s+live 100%/, hud);
    const s = await stats(page);
    assert.match(s.ao.bakeId, /^[0-9a-f]{16}$/);
    assert.equal(s.textures?.bakeId, s.ao.bakeId, 'the session shades with the converged bake\'s textures');
    await screenshot(page, 'live-1-converged');

    // The panel shows the live bake converged and the job it became, for this crop.
    const panel = page.locator('.bakes');
    assert.equal(await panel.locator('.live-bake').getAttribute('data-state'), 'converged');
    await waitFor(page, (id) => document.querySelector(`li.job[data-id="${id}"]`)?.dataset.state === 'done', s.ao.bakeId,
      { what: 'the live bake in the job list' });
    assert.equal(await panel.locator(`li.job[data-id="${s.ao.bakeId}"] .crop`).textContent(), 'this crop');

    // Save as bake of the same crop is answered at once: the same job, already done.
    await panel.locator('button.submit').click();
    await waitFor(page, () => /identical bake exists/.test(document.querySelector('.bakes .message')?.textContent ?? ''), undefined,
      { what: 'the instant answer' });
    assert.match(await panel.locator('.message').textContent(), new RegExp(`${s.ao.bakeId.slice(0, 8)}, done`));

    // And the AO is real: turning it off changes the picture.
    const shaded = await viewPixels(page);
    const n = (await stats(page)).framesDrawn;
    await ao.uncheck();
    await waitFor(page, () => window.__vicinity.ao?.kind === 'off', undefined, { what: 'a frame without AO' });
    await waitForFinalFrame(page, n);
    // Of the pixels that show particles (the half ball covers a small part of the view), most change.
    const difference = changed(shaded, await viewPixels(page)) / nonBackground(shaded);
    assert.ok(difference > 0.2, `AO changed ${(difference * 100).toFixed(1)}% of the particles' pixels`);
    assert.equal((await stats(page)).ao.kind, 'off');
    assert.deepEqual(problems, []);
  });
});
