// The only module that knows the shapes of the wire messages (generated from proto/vicinity.proto
// into src/gen/ at build time). The rest of the client speaks in the plain types below.
import { create, fromBinary, type MessageInitShape, toBinary } from '@bufbuild/protobuf';
import {
  ClientMessageSchema,
  Codec,
  type ClientMessage,
  type ServerMessage,
  ServerMessageSchema,
  type Vec3 as PbVec3,
  Quality,
  type SeriesSteps as PbSeriesSteps,
  type SeriesSummary as PbSeriesSummary,
  type StepShown as PbStepShown,
  type StepSummary as PbStepSummary,
} from './gen/vicinity_pb';
import type { Bounds } from './camera';
import type { CameraState } from './camera';
import type { CropState } from './crop';
import type { Vec3 } from './vec3';

export { Codec, Quality };
export type { ServerMessage };
export type { BakeProgress, EdgeOverlay, Frame, LiveAo, LiveAoSummary, TextureSummary, Welcome } from './gen/vicinity_pb';

export const PROTOCOL_VERSION = 1;

export interface EdgeSettings {
  enabled: boolean;
  threshold: number;
  graded: boolean;
  kernel: 3 | 5;
}

export interface ShadingSettings {
  attribute: string;
  colormap: string;
  /** null: the attribute's range over the whole scene (the server's default). */
  range: { lo: number; hi: number } | null;
  log: boolean;
  shadows: boolean;
  ao: boolean;
  /** Towards the light, world frame; null: the server's default (from the camera's upper left). */
  lightDir: Vec3 | null;
}

/** Everything a client sends, as plain data. */
export type Outgoing =
  | { kind: 'hello'; width: number; height: number; codec: Codec }
  | { kind: 'camera'; seq: number; camera: CameraState }
  | { kind: 'crop'; crop: CropState }
  | { kind: 'edges'; edges: EdgeSettings }
  | { kind: 'shading'; shading: ShadingSettings }
  | { kind: 'quality'; still: boolean }
  | { kind: 'selectScene'; sceneId: string }
  | { kind: 'useTextures'; bakeId: string }
  | { kind: 'snapshot' }
  | { kind: 'selectStep'; index: number };

const vec = (v: Vec3) => ({ x: v[0], y: v[1], z: v[2] });
export const fromVec = (v: PbVec3 | undefined): Vec3 => (v ? [v.x, v.y, v.z] : [0, 0, 0]);

type ClientInit = MessageInitShape<typeof ClientMessageSchema>;

function toMessage(m: Outgoing): ClientMessage {
  const kind = ((): ClientInit['kind'] => {
    switch (m.kind) {
      case 'hello':
        return {
          case: 'hello',
          value: {
            protocolVersion: PROTOCOL_VERSION,
            viewportWidth: m.width,
            viewportHeight: m.height,
            preferredCodec: m.codec,
          },
        };
      case 'camera': {
        const c = m.camera;
        return {
          case: 'camera',
          value: {
            seq: BigInt(m.seq),
            eye: vec(c.eye),
            target: vec(c.target),
            up: vec(c.up),
            fovDeg: c.fovDeg,
            orthographic: c.orthographic,
            orthoHeight: c.orthographic ? c.orthoHeight : 0,
          },
        };
      }
      case 'crop': {
        const { box, attribute } = m.crop;
        return {
          case: 'crop',
          value: {
            box: box ? { min: vec(box.min), max: vec(box.max) } : undefined,
            attribute: attribute ? { name: attribute.name, range: { lo: attribute.lo, hi: attribute.hi } } : undefined,
          },
        };
      }
      case 'edges':
        return { case: 'edges', value: { ...m.edges } };
      case 'shading': {
        const s = m.shading;
        return {
          case: 'shading',
          value: {
            attribute: s.attribute,
            colormap: s.colormap,
            range: s.range ?? undefined,
            log: s.log,
            shadows: s.shadows,
            ao: s.ao,
            lightDir: s.lightDir ? vec(s.lightDir) : undefined,
          },
        };
      }
      case 'quality':
        return {
          case: 'quality',
          value: {
            quality: m.still ? Quality.STILL : Quality.INTERACTIVE,
          },
        };
      case 'selectScene':
        return { case: 'selectScene', value: { sceneId: m.sceneId } };
      case 'useTextures':
        return { case: 'useTextures', value: { bakeId: m.bakeId } };
      case 'snapshot':
        return { case: 'snapshot', value: {} };
      case 'selectStep':
        return { case: 'selectStep', value: { index: m.index } };
    }
  })();
  return create(ClientMessageSchema, { kind });
}

// ---- a series of timesteps, as plain data ----

/** One step of a series (StepSummary). */
export interface StepInfo {
  index: number;
  /** The file's timestep value (LAMMPS ITEM: TIMESTEP, XYZ step=, a numbered file's number). */
  timestep: number;
  count: number;
  /** Simulation time, when the file gives one. */
  time: number | null;
}

/** Welcome.series: the scene is a series of timesteps. */
export interface SeriesInfo {
  seriesId: string;
  steps: StepInfo[];
  /** The step this session shows. */
  step: number;
  /** serve --follow: appended steps are pushed as SeriesSteps. */
  follow: boolean;
  stepCacheBytes: number;
}

/** StepShown: the session shows a new step now. */
export interface StepShownInfo {
  step: StepInfo;
  /** "<series_id>@<index>": bakes of this step name it. */
  sceneId: string;
  bounds: Bounds | null;
  /** This step's own min/max of each attribute (the per-step colour range). */
  attributes: { name: string; min: number; max: number }[];
  /** The textures this step is shaded with; available = false: no baked AO for this step. */
  textures: { available: boolean; crop: string; bakeId: string };
  loadMs: number;
  prefetched: boolean;
}

/** SeriesSteps (serve --follow): the whole step list now, and why it was listed anew when it was not an append. */
export interface SeriesStepsInfo {
  seriesId: string;
  steps: StepInfo[];
  message: string;
}

export function stepOf(s: PbStepSummary | undefined): StepInfo {
  return {
    index: s?.index ?? 0,
    timestep: Number(s?.timestep ?? 0n),
    count: Number(s?.count ?? 0n),
    time: s?.hasTime ? s.time : null,
  };
}

/** The Welcome's series, or null for a single scene. */
export function seriesOf(s: PbSeriesSummary | undefined): SeriesInfo | null {
  if (!s) return null;
  return {
    seriesId: s.seriesId,
    steps: s.steps.map(stepOf),
    step: s.step,
    follow: s.follow,
    stepCacheBytes: Number(s.stepCacheBytes),
  };
}

export function stepShownOf(m: PbStepShown): StepShownInfo {
  const t = m.textures;
  return {
    step: stepOf(m.step),
    sceneId: m.sceneId,
    bounds: m.bounds ? { min: fromVec(m.bounds.min), max: fromVec(m.bounds.max) } : null,
    attributes: m.attributes.map((a) => ({ name: a.name, min: a.min, max: a.max })),
    textures: { available: t?.available ?? false, crop: t?.crop ?? '', bakeId: t?.bakeId ?? '' },
    loadMs: m.loadMs,
    prefetched: m.prefetched,
  };
}

export function seriesStepsOf(m: PbSeriesSteps): SeriesStepsInfo {
  return { seriesId: m.seriesId, steps: m.steps.map(stepOf), message: m.message };
}

export function encodeClient(m: Outgoing): Uint8Array {
  return toBinary(ClientMessageSchema, toMessage(m));
}

export function decodeServer(bytes: Uint8Array): ServerMessage {
  return fromBinary(ServerMessageSchema, bytes);
}

/** For tests: the wire bytes of a ServerMessage (what the server would send). */
export function encodeServer(init: MessageInitShape<typeof ServerMessageSchema>): Uint8Array {
  return toBinary(ServerMessageSchema, create(ServerMessageSchema, init));
}

/** For tests: a ClientMessage back from its bytes (what the server would parse). */
export function decodeClient(bytes: Uint8Array): ClientMessage {
  return fromBinary(ClientMessageSchema, bytes);
}
