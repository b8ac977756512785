// Protocol encoding and decoding: every message the client sends survives a round trip through
// the generated code with the values the server will read, and server messages decode.
import { describe, expect, it } from 'vitest';
import { ALL, describeCrop, formatG17, parseCrop, shortCrop } from '../src/crop';
import {
  Codec, decodeClient, decodeServer, encodeClient, encodeServer, PROTOCOL_VERSION, seriesOf, seriesStepsOf, stepShownOf,
} from '../src/protocol';
import { execFileSync } from 'node:child_process';

describe('client messages', () => {
  it('hello', () => {
    const m = decodeClient(encodeClient({ kind: 'hello', width: 1280, height: 720, codec: Codec.JPEG }));
    expect(m.kind.case).toBe('hello');
    expect(m.kind.value).toMatchObject({ protocolVersion: PROTOCOL_VERSION, viewportWidth: 1280, viewportHeight: 720, preferredCodec: Codec.JPEG });
  });

  it('camera, with a 64-bit seq and exact doubles', () => {
    const camera = { eye: [1e6 + 0.1, -2.5, 3] as const, target: [0, 0, 0] as const, up: [0, 0, 1] as const, fovDeg: 37.5, orthographic: false, orthoHeight: 9 };
    const m = decodeClient(encodeClient({ kind: 'camera', seq: 2 ** 40 + 3, camera }));
    if (m.kind.case !== 'camera') throw new Error(m.kind.case);
    const c = m.kind.value;
    expect(c.seq).toBe(BigInt(2 ** 40 + 3));
    expect([c.eye!.x, c.eye!.y, c.eye!.z]).toEqual([1e6 + 0.1, -2.5, 3]);
    expect(c.fovDeg).toBe(37.5);
    expect(c.orthographic).toBe(false);
    expect(c.orthoHeight).toBe(0); // only meaningful (and validated) when orthographic
  });

  it('crop: absent parts stay absent, so an empty crop means every particle', () => {
    const empty = decodeClient(encodeClient({ kind: 'crop', crop: ALL }));
    if (empty.kind.case !== 'crop') throw new Error(empty.kind.case);
    expect(empty.kind.value.box).toBeUndefined();
    expect(empty.kind.value.attribute).toBeUndefined();
    const full = decodeClient(encodeClient({
      kind: 'crop',
      crop: { box: { min: [-1, -1, -1], max: [1, 1, 0.1] }, attribute: { name: 'temperature', lo: 0.5, hi: 2 } },
    }));
    if (full.kind.case !== 'crop') throw new Error(full.kind.case);
    expect(full.kind.value.box!.max).toMatchObject({ x: 1, y: 1, z: 0.1 });
    expect(full.kind.value.attribute).toMatchObject({ name: 'temperature', range: { lo: 0.5, hi: 2 } });
  });

  it('edges and shading, with the optional range and light absent or present', () => {
    const e = decodeClient(encodeClient({ kind: 'edges', edges: { enabled: true, threshold: 2.5, graded: true, kernel: 5 } }));
    expect(e.kind.value).toMatchObject({ enabled: true, threshold: 2.5, graded: true, kernel: 5 });
    const base = { attribute: 'temperature', colormap: 'magma', log: true, shadows: true, ao: false };
    const auto = decodeClient(encodeClient({ kind: 'shading', shading: { ...base, range: null, lightDir: null } }));
    if (auto.kind.case !== 'shading') throw new Error(auto.kind.case);
    expect(auto.kind.value.range).toBeUndefined();
    expect(auto.kind.value.lightDir).toBeUndefined();
    expect(auto.kind.value).toMatchObject(base);
    const fixed = decodeClient(encodeClient({ kind: 'shading', shading: { ...base, range: { lo: 1, hi: 3 }, lightDir: [0, 0, 1] } }));
    if (fixed.kind.case !== 'shading') throw new Error(fixed.kind.case);
    expect(fixed.kind.value.range).toMatchObject({ lo: 1, hi: 3 });
    expect(fixed.kind.value.lightDir).toMatchObject({ x: 0, y: 0, z: 1 });
  });

  it('quality, select_scene and use_textures', () => {
    expect(decodeClient(encodeClient({ kind: 'quality', still: true })).kind.value).toMatchObject({ quality: 1 });
    expect(decodeClient(encodeClient({ kind: 'selectScene', sceneId: 'fireball-2' })).kind).toMatchObject({ case: 'selectScene', value: { sceneId: 'fireball-2' } });
    expect(decodeClient(encodeClient({ kind: 'useTextures', bakeId: '3f2a9c0d11e2b4a7' })).kind).toMatchObject({ case: 'useTextures', value: { bakeId: '3f2a9c0d11e2b4a7' } });
  });

  it('select_step, step 0 included (a proto3 default the oneof still carries)', () => {
    expect(decodeClient(encodeClient({ kind: 'selectStep', index: 4 })).kind).toMatchObject({ case: 'selectStep', value: { index: 4 } });
    expect(decodeClient(encodeClient({ kind: 'selectStep', index: 0 })).kind).toMatchObject({ case: 'selectStep', value: { index: 0 } });
  });
});

describe('server messages', () => {
  it('a Frame decodes with its payload, 64-bit ids and timings', () => {
    const payload = Uint8Array.from([1, 2, 3, 250]);
    const m = decodeServer(encodeServer({
      kind: { case: 'frame', value: { frameId: 7n, cameraSeq: 2n ** 40n, width: 640, height: 360, codec: Codec.ZSTD_RGB, filter: 2, payload, reduce: 2, final: false, timings: { renderMs: 12.5, encodeMs: 1.25 } } },
    }));
    if (m.kind.case !== 'frame') throw new Error(m.kind.case);
    expect(m.kind.value).toMatchObject({ frameId: 7n, cameraSeq: 2n ** 40n, width: 640, height: 360, filter: 2, reduce: 2, final: false });
    expect([...m.kind.value.payload]).toEqual([1, 2, 3, 250]);
    expect(m.kind.value.timings).toMatchObject({ renderMs: 12.5, encodeMs: 1.25 });
  });

  it('a Welcome decodes with bounds, attributes, textures and the default camera', () => {
    const m = decodeServer(encodeServer({
      kind: {
        case: 'welcome',
        value: {
          protocolVersion: 1, count: 20000n, sceneId: 'fireball',
          bounds: { min: { x: -1, y: -1, z: -1 }, max: { x: 1, y: 1, z: 1 } },
          attributes: [{ name: 'temperature', min: 0.1, max: 3.2 }],
          textures: { available: true, crop: 'box -1,-1,-1..1,1,0.10000000000000001', resolution: 16 },
          defaultCamera: { eye: { x: 0, y: -5, z: 0 }, target: {}, up: { z: 1 }, fovDeg: 40 },
        },
      },
    }));
    if (m.kind.case !== 'welcome') throw new Error(m.kind.case);
    const w = m.kind.value;
    expect(w.count).toBe(20000n);
    expect(w.attributes[0]).toMatchObject({ name: 'temperature', min: 0.1, max: 3.2 });
    expect(parseCrop(w.textures!.crop)).toEqual({ box: { min: [-1, -1, -1], max: [1, 1, 0.1] }, attribute: null });
    expect(w.defaultCamera!.up).toMatchObject({ x: 0, y: 0, z: 1 });
  });
});

describe('series messages', () => {
  const steps = [
    { index: 0, timestep: 0n, count: 3000n },
    { index: 1, timestep: 100n, count: 3000n, time: 0.25, hasTime: true },
    { index: 2, timestep: 2n ** 40n, count: 2999n },
  ];

  it('a Welcome of a series gives its steps, the current step and follow; a single scene has none', () => {
    const m = decodeServer(encodeServer({
      kind: { case: 'welcome', value: { sceneId: 'run', series: { steps, step: 1, follow: true, stepCacheBytes: 1n << 31n, seriesId: 'run' } } },
    }));
    if (m.kind.case !== 'welcome') throw new Error(m.kind.case);
    expect(seriesOf(m.kind.value.series)).toEqual({
      seriesId: 'run',
      step: 1,
      follow: true,
      stepCacheBytes: 2 ** 31,
      steps: [
        { index: 0, timestep: 0, count: 3000, time: null },
        { index: 1, timestep: 100, count: 3000, time: 0.25 },
        { index: 2, timestep: 2 ** 40, count: 2999, time: null },
      ],
    });
    const single = decodeServer(encodeServer({ kind: { case: 'welcome', value: { sceneId: 'fireball' } } }));
    if (single.kind.case !== 'welcome') throw new Error(single.kind.case);
    expect(seriesOf(single.kind.value.series)).toBeNull();
  });

  it('StepShown decodes into the step, its scene id, bounds, per-step ranges and textures', () => {
    const m = decodeServer(encodeServer({
      kind: {
        case: 'stepShown',
        value: {
          step: steps[1], sceneId: 'run@1',
          bounds: { min: { x: -1, y: -2, z: 0 }, max: { x: 1, y: 2, z: 4.5 } },
          attributes: [{ name: 'speed', min: 0.125, max: 3.5 }],
          textures: { available: false },
          loadMs: 12.5, prefetched: false,
        },
      },
    }));
    if (m.kind.case !== 'stepShown') throw new Error(m.kind.case);
    expect(stepShownOf(m.kind.value)).toEqual({
      step: { index: 1, timestep: 100, count: 3000, time: 0.25 },
      sceneId: 'run@1',
      bounds: { min: [-1, -2, 0], max: [1, 2, 4.5] },
      attributes: [{ name: 'speed', min: 0.125, max: 3.5 }],
      textures: { available: false, crop: '', bakeId: '' },
      loadMs: 12.5,
      prefetched: false,
    });
    // Absent parts read as absent, not as a zero box or a texture set.
    const bare = decodeServer(encodeServer({ kind: { case: 'stepShown', value: { sceneId: 'run@0', prefetched: true } } }));
    if (bare.kind.case !== 'stepShown') throw new Error(bare.kind.case);
    expect(stepShownOf(bare.kind.value)).toMatchObject({ step: { index: 0 }, bounds: null, textures: { available: false }, prefetched: true });
  });

  it('SeriesSteps and the Frame\'s step', () => {
    const m = decodeServer(encodeServer({ kind: { case: 'seriesSteps', value: { seriesId: 'run', steps, message: 'run.lammpstrj shrank: listed again' } } }));
    if (m.kind.case !== 'seriesSteps') throw new Error(m.kind.case);
    const s = seriesStepsOf(m.kind.value);
    expect(s.steps.map((x) => x.timestep)).toEqual([0, 100, 2 ** 40]);
    expect(s).toMatchObject({ seriesId: 'run', message: 'run.lammpstrj shrank: listed again' });
    const f = decodeServer(encodeServer({ kind: { case: 'frame', value: { frameId: 3n, step: 5 } } }));
    if (f.kind.case !== 'frame') throw new Error(f.kind.case);
    expect(f.kind.value.step).toBe(5);
  });
});

describe('canonical crop descriptions', () => {
  it('formatG17 is printf("%.17g") (compared with Python, whose % formatting is C\'s)', () => {
    const values = [0, 1, -1, 0.1, 1 / 3, -2.5e-7, 1e-4, 9.999999999999999e-5, 123456789012345680, 1e17, 1e21, 3.14159, 1e300, -0.5, 1e16, 12345.678];
    const python = execFileSync('/usr/bin/python3', ['-c', `import sys\nfor v in sys.argv[1:]: print('%.17g' % float(v))`, ...values.map((v) => v.toExponential(20))], { encoding: 'utf8' }).trim().split('\n');
    expect(values.map(formatG17)).toEqual(python);
  });

  it('describes and parses crops as the server does', () => {
    expect(describeCrop(ALL)).toBe('all');
    const crop = { box: { min: [-1, -1, -1] as const, max: [1, 1, 0.1] as const }, attribute: { name: 'temperature', lo: 0.5, hi: 2 } };
    const text = describeCrop(crop);
    expect(text).toBe('box -1,-1,-1..1,1,0.10000000000000001; attribute temperature in [0.5, 2]');
    expect(parseCrop(text)).toEqual(crop);
    expect(describeCrop({ box: null, attribute: crop.attribute })).toBe('attribute temperature in [0.5, 2]');
    expect(shortCrop("crop 'box -0.49726510979235172,-1,-1..1,1,0.10000000000000001'")).toBe("crop 'box -0.4973,-1,-1..1,1,0.1'");
    expect(parseCrop('box 1,2..3')).toBeNull();
    expect(parseCrop('nonsense')).toBeNull();
  });
});
