// What a frame's ambient occlusion is, in the viewer's words: off, baked textures, or the
// server's live bake of the crop (docs/LIVE_AO.md) with how far it has converged for the pixels
// in view. One place, so the HUD, the Bakes panel and the tests agree.
import type { LiveAo } from '../protocol';

export type AoState =
  | { kind: 'off' }
  | { kind: 'baked'; bakeId: string }
  | {
      kind: 'live';
      state: 'starting' | 'baking' | 'converged' | 'unavailable';
      /** Share of the frame's samples on particles whose AO is final: every texel read is the converged bake's (0..1). */
      visible: number;
      /** ... and at least a first estimate. */
      estimated: number;
      particles: number;
      converged: number;
      /** Particles whose texture came exactly from a bake of an earlier crop (bounded rays). */
      reused: number;
      /** Particles shown with an earlier crop's texture as a stand-in until baked again (serve --live-ao-reuse-beyond). */
      provisional: number;
      seconds: number;
      bakeId: string;
      message: string;
    };

/** The state of a frame: `live` when it carries LiveAo, else baked when AO is on with textures. */
export function aoOfFrame(live: LiveAo | undefined, aoOn: boolean, bakeId: string | null): AoState {
  if (!aoOn) return { kind: 'off' };
  if (live) {
    const state = (['starting', 'baking', 'converged', 'unavailable'] as const).find((s) => s === live.state) ?? 'starting';
    return {
      kind: 'live',
      state,
      visible: live.visibleConverged,
      estimated: live.visibleEstimated,
      particles: Number(live.particles),
      converged: Number(live.converged),
      reused: Number(live.reused),
      provisional: Number(live.provisional),
      seconds: live.seconds,
      bakeId: live.bakeId,
      message: live.message,
    };
  }
  return bakeId !== null ? { kind: 'baked', bakeId } : { kind: 'off' };
}

export function percent(x: number): string {
  return `${Math.floor(Math.min(Math.max(x, 0), 1) * 100)}%`;
}

/**
 * One line: "live 47% (crop 12%)", "live 47% (crop 12%, 300 stand-ins)", "live 100%", "live: unavailable",
 * "baked 0123abcd", "off". Stand-ins are named while the bake runs: their AO is an earlier crop's, not yet this one's.
 */
export function describeAo(ao: AoState): string {
  switch (ao.kind) {
    case 'off':
      return 'off';
    case 'baked':
      return ao.bakeId ? `baked ${ao.bakeId.slice(0, 8)}` : 'baked';
    case 'live':
      if (ao.state === 'unavailable') return 'live: unavailable';
      if (ao.state === 'starting') return 'live: starting';
      if (ao.state === 'converged') return 'live 100%';
      return `live ${percent(ao.visible)} (crop ${percent(ao.particles > 0 ? ao.converged / ao.particles : 0)}${standIns(ao.provisional)})`;
  }
}

function standIns(provisional: number): string {
  if (provisional <= 0) return '';
  return provisional === 1 ? ', 1 stand-in' : `, ${provisional} stand-ins`;
}
