// The viewer's words for a frame's AO: the HUD line and the state the Bakes panel shows, from
// the Frame's LiveAo (the server's live bake of the crop) or the session's baked textures.
import { create } from '@bufbuild/protobuf';
import { describe, expect, it } from 'vitest';
import { LiveAoSchema } from '../src/gen/vicinity_pb';
import { aoOfFrame, describeAo } from '../src/view/aoState';

const live = (init: Parameters<typeof create<typeof LiveAoSchema>>[1]) => create(LiveAoSchema, init);

describe('ao state', () => {
  it('is off when AO is off, whatever the frame says', () => {
    expect(aoOfFrame(live({ state: 'baking' }), false, 'abc')).toEqual({ kind: 'off' });
    expect(describeAo(aoOfFrame(undefined, false, null))).toBe('off');
  });

  it('is baked when the session has textures for the crop and the frame has no live bake', () => {
    expect(aoOfFrame(undefined, true, '0123456789abcdef')).toEqual({ kind: 'baked', bakeId: '0123456789abcdef' });
    expect(describeAo({ kind: 'baked', bakeId: '0123456789abcdef' })).toBe('baked 01234567');
    expect(aoOfFrame(undefined, true, null)).toEqual({ kind: 'off' });
  });

  it('shows the live bake as the share of visible pixels converged, and of the crop', () => {
    const ao = aoOfFrame(live({ state: 'baking', visibleConverged: 0.4749, visibleEstimated: 1, particles: 1000n, converged: 125n, seconds: 2.5 }), true, null);
    expect(ao).toMatchObject({ kind: 'live', state: 'baking', visible: 0.4749, particles: 1000, converged: 125 });
    expect(describeAo(ao)).toBe('live 47% (crop 12%)');
    expect(describeAo(aoOfFrame(live({ state: 'converged', visibleConverged: 1, bakeId: 'x' }), true, null))).toBe('live 100%');
    expect(describeAo(aoOfFrame(live({ state: 'unavailable', message: 'too big' }), true, null))).toBe('live: unavailable');
    // A state newer than this client reads as starting, never as converged.
    expect(aoOfFrame(live({ state: 'paused' }), true, null)).toMatchObject({ kind: 'live', state: 'starting' });
  });

  it('names the stand-ins while the bake runs, and carries what was reused', () => {
    const ao = aoOfFrame(live({ state: 'baking', visibleConverged: 0.5, particles: 1000n, converged: 100n, reused: 40n, provisional: 300n }), true, null);
    expect(ao).toMatchObject({ kind: 'live', reused: 40, provisional: 300 });
    expect(describeAo(ao)).toBe('live 50% (crop 10%, 300 stand-ins)');
    expect(describeAo(aoOfFrame(live({ state: 'baking', visibleConverged: 0.5, particles: 10n, converged: 1n, provisional: 1n }), true, null))).toBe(
      'live 50% (crop 10%, 1 stand-in)',
    );
    expect(describeAo(aoOfFrame(live({ state: 'converged', visibleConverged: 1, provisional: 300n }), true, null))).toBe('live 100%');
  });

  it('never shows more than 100% or less than 0%', () => {
    expect(describeAo(aoOfFrame(live({ state: 'baking', visibleConverged: 1.2, particles: 10n, converged: 20n }), true, null))).toBe('live 100% (crop 100%)');
    expect(describeAo(aoOfFrame(live({ state: 'baking', visibleConverged: -1, particles: 0n }), true, null))).toBe('live 0% (crop 0%)');
  });
});
