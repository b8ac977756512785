// View presets and the up axis: the camera on the +axis side looking back, the chosen up kept
// (or the next axis when looking along it), and the choice stored across reloads.
import { describe, expect, it } from 'vitest';
import type { CameraState } from '../src/camera';
import { axisVector, axisView, saveUpAxis, savedUpAxis, withUp } from '../src/view/viewPresets';

const camera: CameraState = { eye: [3, -4, 2], target: [1, 1, 1], up: [0, 0, 1], fovDeg: 40, orthographic: false, orthoHeight: 1 };
const distance = Math.hypot(2, -5, 1);

describe('view presets', () => {
  it('puts the eye on the +axis side at the same distance, looking back', () => {
    const x = axisView(camera, 'x', '+z');
    expect(x.target).toEqual(camera.target);
    expect(x.eye[0]).toBeCloseTo(1 + distance);
    expect([x.eye[1], x.eye[2]]).toEqual([1, 1]);
    expect(x.up).toEqual([0, 0, 1]);
  });

  it('looking along the up axis, up is the next axis', () => {
    expect(axisView(camera, 'z', '+z').up).toEqual([1, 0, 0]);
    expect(axisView(camera, 'y', '-y').up).toEqual([0, 0, 1]);
    expect(axisView(camera, 'x', '+y').up).toEqual([0, 1, 0]);
  });

  it('turns the up of the current view, keeping eye and target; a view along the axis is left alone', () => {
    const y = withUp(camera, '+y');
    expect(y.up).toEqual([0, 1, 0]);
    expect([y.eye, y.target]).toEqual([camera.eye, camera.target]);
    const along = { ...camera, eye: [1, 1, 5] as [number, number, number] };
    expect(withUp(along, '-z')).toBe(along);
    expect(axisVector('-x')).toEqual([-1, 0, 0]);
  });

  it('keeps the choice across reloads, ignoring what it does not know', () => {
    const store = new Map<string, string>();
    const storage = { getItem: (k: string) => store.get(k) ?? null, setItem: (k: string, v: string) => void store.set(k, v) };
    expect(savedUpAxis(storage)).toBeNull();
    saveUpAxis(storage, '-y');
    expect(savedUpAxis(storage)).toBe('-y');
    store.set('vicinity.upAxis', 'sideways');
    expect(savedUpAxis(storage)).toBeNull();
  });
});
