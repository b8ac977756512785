// Which way is up, and the axis views: the viewer's view presets (+X, +Y, +Z: the camera on that
// side of the target, looking back along the axis) and the user's up axis, kept across reloads
// (localStorage), for scenes whose gravity is not -z (an MPM dam break with gravity along -y lies
// on its side with +z up). Pure functions of the camera state; App applies them.
import type { CameraState } from '../camera';
import { type Vec3, add, cross, dot, length, normalize, scale, sub } from '../vec3';

export const UP_AXES = ['+x', '+y', '+z', '-x', '-y', '-z'] as const;
export type UpAxis = (typeof UP_AXES)[number];
export type ViewAxis = 'x' | 'y' | 'z';

const STORAGE_KEY = 'vicinity.upAxis';

export function axisVector(axis: UpAxis): Vec3 {
  const sign = axis[0] === '-' ? -1 : 1;
  const i = 'xyz'.indexOf(axis[1]!);
  return [i === 0 ? sign : 0, i === 1 ? sign : 0, i === 2 ? sign : 0];
}

/** The camera with its up turned to `axis`, eye and target unchanged (a view along the axis keeps its up). */
export function withUp(camera: CameraState, axis: UpAxis): CameraState {
  const up = axisVector(axis);
  const forward = normalize(sub(camera.target, camera.eye));
  if (length(cross(forward, up)) < 1e-6) return camera;
  return { ...camera, up };
}

/**
 * The camera on the +axis side of its target at the same distance, looking back along the axis,
 * with `upAxis` up; looking along the up axis itself, up becomes the next axis (the view from +z
 * with z up has y up, as OVITO's top view).
 */
export function axisView(camera: CameraState, axis: ViewAxis, upAxis: UpAxis): CameraState {
  const direction = axisVector(`+${axis}`);
  const distance = length(sub(camera.eye, camera.target)) || 1;
  let up = axisVector(upAxis);
  if (Math.abs(dot(up, direction)) > 0.5) up = axisVector(`+${'xyz'[('xyz'.indexOf(upAxis[1]!) + 1) % 3]}` as UpAxis);
  return { ...camera, eye: add(camera.target, scale(direction, distance)), up };
}

export function savedUpAxis(storage: Pick<Storage, 'getItem'> | undefined): UpAxis | null {
  const value = storage?.getItem(STORAGE_KEY) ?? null;
  return (UP_AXES as readonly string[]).includes(value ?? '') ? (value as UpAxis) : null;
}

export function saveUpAxis(storage: Pick<Storage, 'setItem'> | undefined, axis: UpAxis): void {
  try {
    storage?.setItem(STORAGE_KEY, axis);
  } catch {
    // Private windows may refuse storage: the choice then lasts for this page only.
  }
}
