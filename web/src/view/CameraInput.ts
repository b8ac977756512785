// Maps pointer, wheel, touch and keyboard input onto the OrbitCamera. It only changes the camera
// and calls onChange; app.ts sends the result at most once per animation frame however many
// events arrive in between.
import type { OrbitCamera } from '../camera';
import type { StepAction } from './playback';

export interface CameraInputEvents {
  /** The camera changed. */
  change(): void;
  /** A keyboard shortcut that is not a camera move (see SHORTCUTS). */
  action(name: ShortcutAction): void;
  /** The scene is a series: ← → step instead of orbiting, Space plays, Home / End go to the ends. */
  series(): boolean;
}

export type ShortcutAction =
  | 'reset' | 'fit' | 'edges' | 'snapshot' | 'snapshotExr' | 'hud' | 'thresholdDown' | 'thresholdUp' | 'viewX' | 'viewY' | 'viewZ'
  | StepAction;

/** The keyboard shortcuts, for the help text and docs/WEB.md. */
export const SHORTCUTS: readonly [string, string][] = [
  ['drag', 'orbit (trackball)'],
  ['shift/right/middle drag', 'pan'],
  ['wheel, pinch', 'zoom'],
  ['arrows', 'orbit (shift: pan); in a series ← → step'],
  ['+ / -', 'zoom in / out'],
  ['R', 'reset to the default view'],
  ['F', 'fit the crop box'],
  ['E', 'edges on / off'],
  ['[ / ]', 'edge threshold down / up'],
  ['P', 'snapshot (PNG)'],
  ['X', 'snapshot (OpenEXR with depth, rendered by the server)'],
  ['H', 'HUD on / off'],
  ['1 / 2 / 3', 'view from +X / +Y / +Z (with the chosen up axis)'],
  ['← / → or , / .', 'a series: step back / forward'],
  ['Space', 'a series: play / pause'],
  ['Home / End', 'a series: first / last step'],
];

/** The timeline's keys, when the scene is a series (without shift: shift + ← → still pans). */
const SERIES_KEYS: Record<string, StepAction> = {
  ArrowLeft: 'stepBack',
  ArrowRight: 'stepForward',
  ',': 'stepBack',
  '.': 'stepForward',
  ' ': 'play',
  Home: 'firstStep',
  End: 'lastStep',
};

/** Inputs whose keys are not text: the shortcuts go on working while one of them has the focus. */
const NOT_TEXT = new Set(['range', 'checkbox', 'radio', 'button', 'submit', 'reset', 'color']);

/** A field the user types in: shortcuts stay out of its way. */
function typingIn(target: HTMLElement | null): boolean {
  if (!target) return false;
  if (target.isContentEditable || target.tagName === 'SELECT' || target.tagName === 'TEXTAREA') return true;
  return target instanceof HTMLInputElement && !NOT_TEXT.has(target.type);
}

/** A focused button or check box: Space is its own click, not play / pause. */
function activatedBySpace(target: HTMLElement | null): boolean {
  return target instanceof HTMLButtonElement || (target instanceof HTMLInputElement && (target.type === 'checkbox' || target.type === 'radio'));
}

const KEY_ACTIONS: Record<string, ShortcutAction> = {
  r: 'reset',
  f: 'fit',
  e: 'edges',
  p: 'snapshot',
  x: 'snapshotExr',
  h: 'hud',
  '[': 'thresholdDown',
  ']': 'thresholdUp',
  '1': 'viewX',
  '2': 'viewY',
  '3': 'viewZ',
};

/** Pixels of equivalent drag per arrow key press. */
const KEY_STEP = 24;
/** Zoom factor per wheel pixel (a typical 100-pixel notch zooms by about 16%). */
const WHEEL_ZOOM = 0.0015;

type Pointer = { x: number; y: number; pan: boolean };

export class CameraInput {
  private readonly pointers = new Map<number, Pointer>();
  private readonly abort = new AbortController();

  constructor(
    private readonly element: HTMLElement,
    private readonly camera: OrbitCamera,
    private readonly events: CameraInputEvents,
  ) {
    const options = { signal: this.abort.signal };
    element.style.touchAction = 'none'; // pinch and drag are ours, not the page's
    element.addEventListener('pointerdown', (e) => this.down(e), options);
    element.addEventListener('pointermove', (e) => this.move(e), options);
    element.addEventListener('pointerup', (e) => this.up(e), options);
    element.addEventListener('pointercancel', (e) => this.up(e), options);
    element.addEventListener('wheel', (e) => this.wheel(e), { ...options, passive: false });
    element.addEventListener('contextmenu', (e) => e.preventDefault(), options);
    // Capture phase: lil-gui stops keydown propagation from its panel, so after a click on one
    // of its buttons the shortcuts would otherwise stop working until the view is clicked.
    window.addEventListener('keydown', (e) => this.key(e), { ...options, capture: true });
  }

  dispose(): void {
    this.abort.abort();
    this.pointers.clear();
  }

  private height(): number {
    return Math.max(this.element.clientHeight, 1);
  }

  private down(e: PointerEvent): void {
    // Drags start on the picture's canvases only, not on the help box or notices over it.
    if (!(e.target instanceof HTMLCanvasElement)) return;
    this.element.setPointerCapture(e.pointerId);
    this.pointers.set(e.pointerId, { x: e.clientX, y: e.clientY, pan: e.button !== 0 || e.shiftKey || e.ctrlKey });
  }

  private up(e: PointerEvent): void {
    this.pointers.delete(e.pointerId);
  }

  private move(e: PointerEvent): void {
    const p = this.pointers.get(e.pointerId);
    if (!p) return;
    if (this.pointers.size >= 2) {
      this.pinch(e.pointerId, e.clientX, e.clientY);
      return;
    }
    const dx = e.clientX - p.x;
    const dy = e.clientY - p.y;
    p.x = e.clientX;
    p.y = e.clientY;
    if (dx === 0 && dy === 0) return;
    if (p.pan) this.camera.pan(dx, dy, this.height());
    else this.camera.orbit(dx, dy);
    this.events.change();
  }

  /** Two fingers: the change of their distance zooms, the motion of their midpoint pans. */
  private pinch(id: number, x: number, y: number): void {
    const [a, b] = [...this.pointers.entries()];
    const before = { a: { ...a![1] }, b: { ...b![1] } };
    this.pointers.get(id)!.x = x;
    this.pointers.get(id)!.y = y;
    const after = { a: a![1], b: b![1] };
    const spread = (q: { a: Pointer; b: Pointer }) => Math.hypot(q.a.x - q.b.x, q.a.y - q.b.y);
    const mid = (q: { a: Pointer; b: Pointer }) => [(q.a.x + q.b.x) / 2, (q.a.y + q.b.y) / 2] as const;
    const s0 = spread(before);
    if (s0 > 0) this.camera.zoom(spread(after) / s0);
    const [x0, y0] = mid(before);
    const [x1, y1] = mid(after);
    this.camera.pan(x1 - x0, y1 - y0, this.height());
    this.events.change();
  }

  private wheel(e: WheelEvent): void {
    e.preventDefault();
    // deltaMode 1 is lines (Firefox), 2 pages: bring both to pixels.
    const pixels = e.deltaY * (e.deltaMode === 1 ? 16 : e.deltaMode === 2 ? this.height() : 1);
    this.camera.zoom(Math.exp(-pixels * WHEEL_ZOOM));
    this.events.change();
  }

  private key(e: KeyboardEvent): void {
    const target = e.target instanceof HTMLElement ? e.target : null;
    if (typingIn(target)) return;
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    const stepKey = !e.shiftKey && this.events.series() ? SERIES_KEYS[e.key] : undefined;
    if (stepKey) {
      if (e.key === ' ' && activatedBySpace(target)) return;
      e.preventDefault(); // the slider's own arrow keys, and Space scrolling or clicking
      this.events.action(stepKey);
      return;
    }
    const arrows: Record<string, [number, number]> = {
      ArrowLeft: [-KEY_STEP, 0],
      ArrowRight: [KEY_STEP, 0],
      ArrowUp: [0, -KEY_STEP],
      ArrowDown: [0, KEY_STEP],
    };
    const arrow = arrows[e.key];
    if (arrow) {
      if (e.shiftKey) this.camera.pan(arrow[0], arrow[1], this.height());
      else this.camera.orbit(arrow[0], arrow[1]);
    } else if (e.key === '+' || e.key === '=') {
      this.camera.zoom(1.25);
    } else if (e.key === '-' || e.key === '_') {
      this.camera.zoom(1 / 1.25);
    } else {
      const action = KEY_ACTIONS[e.key.toLowerCase()];
      if (!action) return;
      e.preventDefault();
      this.events.action(action);
      return;
    }
    e.preventDefault();
    this.events.change();
  }
}
