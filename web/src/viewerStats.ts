// The viewer's counters for the end-to-end tests (window.__vicinity, tests/e2e/): status, frames
// and overlays received and drawn, the last camera sent, the session's textures and AO, and for
// a series the timeline's state and the steps shown. The viewer itself never reads them.
import type { Bounds, CameraState } from './camera';
import type { SeriesStats } from './ui/Timeline';
import type { AoState } from './view/aoState';
import type { DrawStats } from './view/FramePresenter';

/** Counters the end-to-end tests read (window.__vicinity); the viewer itself never reads them. */
export interface ViewerStats extends DrawStats {
  status: 'connecting' | 'live' | 'gone';
  framesReceived: number;
  overlaysReceived: number;
  sceneId: string;
  /** The Welcome's radius warning ('' when the radius looks plausible). */
  radiusWarning: string;
  textures: { available: boolean; crop: string; bakeId: string } | null;
  /** The last frame's AO: baked, or the live bake's progress for the view. */
  ao: AoState;
  /** The last camera sent and the scene's bounds: tests predict which side of the view a crop empties. */
  camera: CameraState | null;
  bounds: Bounds | null;
  errors: string[];
  /** SnapshotFiles received (and offered as downloads). */
  snapshots: { filename: string; bytes: number }[];
  /** A series: the timeline's state (refreshed every animation frame); null for a single scene. */
  series: SeriesStats | null;
  selectStepsSent: number;
  /** The steps StepShown named, oldest first (the last 200). */
  stepsShown: number[];
}

declare global {
  interface Window {
    __vicinity?: ViewerStats;
  }
}

/** Steps kept in ViewerStats.stepsShown. */
const STEPS_SHOWN_KEPT = 200;

export function newViewerStats(): ViewerStats {
  return {
    status: 'connecting',
    framesReceived: 0,
    framesDrawn: 0,
    overlaysReceived: 0,
    overlaysDrawn: 0,
    latencyMs: null,
    lastFrame: null,
    codecs: { zstd: 0, jpeg: 0 },
    sceneId: '',
    radiusWarning: '',
    textures: null,
    ao: { kind: 'off' },
    camera: null,
    bounds: null,
    snapshots: [],
    errors: [],
    series: null,
    selectStepsSent: 0,
    stepsShown: [],
  };
}

export function recordStepShown(stats: ViewerStats, step: number): void {
  stats.stepsShown.push(step);
  if (stats.stepsShown.length > STEPS_SHOWN_KEPT) stats.stepsShown.shift();
}
