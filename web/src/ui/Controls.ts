// The settings panel (lil-gui): view actions, crop, edges and shading. It owns the plain values
// the widgets edit and tells the host which group changed; the host turns them into protocol
// messages. Rebuilt for each scene, since the crop sliders and attribute lists come from Welcome.
import GUI, { type Controller } from 'lil-gui';
import type { EdgeSettings, ShadingSettings } from '../protocol';
import type { Bounds } from '../camera';
import type { CropState } from '../crop';
import { COLORMAPS } from '../view/colormap';
import { UP_AXES, type UpAxis } from '../view/viewPresets';
import type { Vec3 } from '../vec3';

export interface AttributeInfo {
  name: string;
  min: number;
  max: number;
}

export interface ControlsHost {
  crop(): void;
  edges(): void;
  shading(): void;
  quality(): void;
  action(name: 'reset' | 'fit' | 'snapshot' | 'snapshotExr' | 'viewX' | 'viewY' | 'viewZ'): void;
  /** The user chose another up axis (kept across reloads by the host). */
  upAxis(axis: UpAxis): void;
}

const NO_ATTRIBUTE = '(none)';
/** Decimals shown for coordinates and values (the values themselves keep full precision). */
const DECIMALS = 4;
const AXES = ['x', 'y', 'z'] as const;

export class Controls {
  readonly gui: GUI;
  private folders: GUI[] = [];
  private attributes: AttributeInfo[] = [];
  /** A series: the shown step's own ranges (StepShown), which "per step" colours by. */
  private stepRanges: AttributeInfo[] = [];
  private series = false;
  private bounds: Bounds = { min: [0, 0, 0], max: [1, 1, 1] };
  private rangeControllers: Controller[] = [];
  /**
   * The box the scene started with (its textures' crop), until a box slider moves: it is sent as
   * given even when it reaches past the scene's bounds, so its canonical text stays the textures'.
   */
  private startBox: CropState['box'] = null;

  readonly crop = { xmin: 0, xmax: 1, ymin: 0, ymax: 1, zmin: 0, zmax: 1, attribute: NO_ATTRIBUTE, lo: 0, hi: 1 };
  /** still: every frame full resolution and lossless (Quality STILL), no drafts while moving. */
  readonly view = { still: false, upAxis: '+z' as UpAxis };
  readonly edges = { enabled: true, threshold: 2, graded: false, kernel: 3 as 3 | 5 };
  readonly shading = {
    attribute: NO_ATTRIBUTE,
    colormap: 'viridis',
    autoRange: true,
    lo: 0,
    hi: 1,
    log: false,
    shadows: true,
    // On by default: baked textures when they match the crop, else the server's live bake of it.
    ao: true,
    customLight: false,
    azimuth: 135,
    elevation: 45,
  };

  constructor(
    container: HTMLElement,
    private readonly host: ControlsHost,
  ) {
    this.gui = new GUI({ container, title: 'Vicinity', width: 300 });
    this.gui.add({ reset: () => host.action('reset') }, 'reset').name('Reset view (R)');
    this.gui.add({ fit: () => host.action('fit') }, 'fit').name('Fit crop (F)');
    this.gui.add({ snapshot: () => host.action('snapshot') }, 'snapshot').name('Snapshot PNG (P)');
    this.gui.add({ snapshotExr: () => host.action('snapshotExr') }, 'snapshotExr').name('Snapshot EXR + depth (X)');
    this.gui.add(this.view, 'still').name('lossless while moving').onChange(() => host.quality());
    const views = this.gui.addFolder('View');
    views.add(this.view, 'upAxis', [...UP_AXES]).name('up axis').onChange(() => host.upAxis(this.view.upAxis));
    views.add({ viewX: () => host.action('viewX') }, 'viewX').name('View from +X (1)');
    views.add({ viewY: () => host.action('viewY') }, 'viewY').name('View from +Y (2)');
    views.add({ viewZ: () => host.action('viewZ') }, 'viewZ').name('View from +Z (3)');
  }

  setUpAxis(axis: UpAxis): void {
    this.view.upAxis = axis;
    this.gui.controllersRecursive().forEach((c) => c.updateDisplay());
  }

  /** A folder for a panel the host builds itself (bakes, scenes). */
  addPanel(title: string, element: HTMLElement, closed = false): void {
    const folder = this.gui.addFolder(title);
    folder.$children.append(element);
    if (closed) folder.close();
  }

  /**
   * New scene: rebuilds the crop, edge and shading folders for its bounds and attributes, with
   * the crop set to `crop` (what the session starts with). For a series the shading's range is
   * "per step" (no range sent: the server colours each step by its own) or "fixed over the
   * series" (the range sent, starting with the one showing when it was chosen).
   */
  setScene(bounds: Bounds, attributes: AttributeInfo[], crop: CropState, series = false): void {
    for (const f of this.folders) f.destroy();
    this.bounds = bounds;
    this.attributes = attributes;
    this.stepRanges = [];
    this.series = series;
    this.setCrop(crop);
    if (!attributes.some((a) => a.name === this.shading.attribute))
      this.shading.attribute = attributes[0]?.name ?? NO_ATTRIBUTE;
    this.autoRange();
    this.folders = [this.cropFolder(), this.edgesFolder(), this.shadingFolder()];
    // Keep the host's panels (bakes, scenes) below the settings.
    for (const f of this.gui.folders) if (!this.folders.includes(f)) this.gui.$children.append(f.domElement);
  }

  cropState(): CropState {
    const c = this.crop;
    const attribute = this.attributes.find((a) => a.name === c.attribute);
    const attributeRange = attribute ? { name: attribute.name, lo: Math.min(c.lo, c.hi), hi: Math.max(c.lo, c.hi) } : null;
    if (this.startBox) return { box: this.startBox, attribute: attributeRange };
    const min: Vec3 = [c.xmin, c.ymin, c.zmin];
    const max: Vec3 = [c.xmax, c.ymax, c.zmax];
    // A box that covers the whole scene is no box: the server then shares the full scene's BVH
    // and describes the crop as "all", as baked textures of the whole scene do.
    const whole = AXES.every((_, i) => min[i]! <= this.bounds.min[i]! && max[i]! >= this.bounds.max[i]!);
    return { box: whole ? null : { min, max }, attribute: attributeRange };
  }

  edgeSettings(): EdgeSettings {
    return { ...this.edges };
  }

  shadingSettings(): ShadingSettings {
    const s = this.shading;
    const attribute = s.attribute === NO_ATTRIBUTE ? '' : s.attribute;
    const el = (s.elevation * Math.PI) / 180;
    const az = (s.azimuth * Math.PI) / 180;
    return {
      attribute,
      colormap: s.colormap,
      range: attribute && !s.autoRange ? { lo: Math.min(s.lo, s.hi), hi: Math.max(s.lo, s.hi) } : null,
      log: s.log,
      shadows: s.shadows,
      ao: s.ao,
      lightDir: s.customLight ? [Math.cos(el) * Math.cos(az), Math.cos(el) * Math.sin(az), Math.sin(el)] : null,
    };
  }

  /** A series showed another step: with the range per step, the legend and the range fields follow its ranges. */
  setStepRanges(ranges: AttributeInfo[]): void {
    this.stepRanges = ranges;
    this.autoRange();
    this.gui.controllersRecursive().forEach((c) => c.updateDisplay());
  }

  /** The range the legend shows: the edited one, or the attribute's over the whole scene (a series: the step's). */
  legendRange(): { lo: number; hi: number } {
    return { lo: Math.min(this.shading.lo, this.shading.hi), hi: Math.max(this.shading.lo, this.shading.hi) };
  }

  setAo(on: boolean): void {
    this.shading.ao = on;
    this.gui.controllersRecursive().forEach((c) => c.updateDisplay());
  }

  /** Nudges the edge threshold by a factor (keyboard shortcut). */
  scaleThreshold(factor: number): void {
    this.edges.threshold = clamp(Number((this.edges.threshold * factor).toPrecision(3)), 0.1, 50);
    this.gui.controllersRecursive().forEach((c) => c.updateDisplay());
    this.host.edges();
  }

  toggleEdges(): void {
    this.edges.enabled = !this.edges.enabled;
    this.gui.controllersRecursive().forEach((c) => c.updateDisplay());
    this.host.edges();
  }

  dispose(): void {
    this.gui.destroy();
  }

  private setCrop(crop: CropState): void {
    const c = this.crop;
    this.startBox = crop.box;
    const b = crop.box ?? this.bounds;
    [c.xmin, c.ymin, c.zmin] = b.min;
    [c.xmax, c.ymax, c.zmax] = b.max;
    const attribute = crop.attribute && this.attributes.find((a) => a.name === crop.attribute!.name);
    c.attribute = attribute ? attribute.name : NO_ATTRIBUTE;
    c.lo = crop.attribute?.lo ?? this.attributes[0]?.min ?? 0;
    c.hi = crop.attribute?.hi ?? this.attributes[0]?.max ?? 1;
  }

  private autoRange(): void {
    const name = this.shading.attribute;
    const a = this.stepRanges.find((x) => x.name === name) ?? this.attributes.find((x) => x.name === name);
    if (!a || !this.shading.autoRange) return;
    this.shading.lo = a.min;
    this.shading.hi = a.max;
  }

  private cropFolder(): GUI {
    const f = this.gui.addFolder('Crop');
    const c = this.crop;
    const { min, max } = this.bounds;
    AXES.forEach((axis, i) => {
      const [lo, hi] = outward(min[i]!, max[i]!);
      const moved = () => {
        this.startBox = null;
        this.host.crop();
      };
      f.add(c, `${axis}min`, lo, hi).name(`${axis} min`).decimals(DECIMALS).onChange(moved);
      f.add(c, `${axis}max`, lo, hi).name(`${axis} max`).decimals(DECIMALS).onChange(moved);
    });
    const names = [NO_ATTRIBUTE, ...this.attributes.map((a) => a.name)];
    const lo = f.add(c, 'lo').name('attribute lo').decimals(DECIMALS).onChange(() => this.host.crop());
    const hi = f.add(c, 'hi').name('attribute hi').decimals(DECIMALS).onChange(() => this.host.crop());
    const fitSliders = () => {
      const a = this.attributes.find((x) => x.name === c.attribute);
      lo.disable(!a);
      hi.disable(!a);
      if (!a) return;
      const [min, max] = outward(a.min, a.max);
      lo.min(min).max(max);
      hi.min(min).max(max);
    };
    f.add(c, 'attribute', names).name('attribute').onChange(() => {
      const a = this.attributes.find((x) => x.name === c.attribute);
      if (a) [c.lo, c.hi] = [a.min, a.max];
      fitSliders();
      f.controllersRecursive().forEach((x) => x.updateDisplay());
      this.host.crop();
    });
    // The attribute row reads better above its range.
    f.$children.insertBefore(f.controllers[f.controllers.length - 1]!.domElement, lo.domElement);
    fitSliders();
    f.add({ reset: () => this.resetCrop(f) }, 'reset').name('Reset crop');
    return f;
  }

  private resetCrop(folder: GUI): void {
    this.setCrop({ box: null, attribute: null });
    this.crop.attribute = NO_ATTRIBUTE;
    folder.controllersRecursive().forEach((x) => x.updateDisplay());
    folder.controllers.filter((x) => x.property === 'lo' || x.property === 'hi').forEach((x) => x.disable(true));
    this.host.crop();
  }

  private edgesFolder(): GUI {
    const f = this.gui.addFolder('Edges');
    const e = this.edges;
    f.add(e, 'enabled').name('edges (E)').onChange(() => this.host.edges());
    f.add(e, 'threshold', 0.1, 20, 0.1).name('threshold').onChange(() => this.host.edges());
    f.add(e, 'graded').onChange(() => this.host.edges());
    f.add(e, 'kernel', { '3x3': 3, '5x5': 5 }).onChange(() => this.host.edges());
    return f;
  }

  private shadingFolder(): GUI {
    const f = this.gui.addFolder('Shading');
    const s = this.shading;
    const names = [NO_ATTRIBUTE, ...this.attributes.map((a) => a.name)];
    this.rangeControllers = [];
    const syncRange = () => {
      const a = this.attributes.find((x) => x.name === s.attribute);
      for (const c of this.rangeControllers) c.disable(!a || s.autoRange);
      f.controllersRecursive().forEach((x) => x.updateDisplay());
    };
    const rangeChanged = () => {
      this.autoRange();
      syncRange();
      this.host.shading();
    };
    f.add(s, 'attribute', names).onChange(rangeChanged);
    f.add(s, 'colormap', [...COLORMAPS]).onChange(() => this.host.shading());
    if (this.series) f.add(s, 'autoRange', { 'per step': true, 'fixed over the series': false }).name('colour range').onChange(rangeChanged);
    else f.add(s, 'autoRange').name('auto range').onChange(rangeChanged);
    this.rangeControllers.push(
      f.add(s, 'lo').name('range lo').decimals(DECIMALS).onChange(() => this.host.shading()),
      f.add(s, 'hi').name('range hi').decimals(DECIMALS).onChange(() => this.host.shading()),
    );
    f.add(s, 'log').onChange(() => this.host.shading());
    f.add(s, 'shadows').onChange(() => this.host.shading());
    f.add(s, 'ao').name('AO (vicinity shading)').onChange(() => this.host.shading());
    f.add(s, 'customLight').name('custom light').onChange(() => {
      light.forEach((c) => c.disable(!s.customLight));
      this.host.shading();
    });
    const light = [
      f.add(s, 'azimuth', -180, 180, 1).name('light azimuth').onChange(() => this.host.shading()),
      f.add(s, 'elevation', -90, 90, 1).name('light elevation').onChange(() => this.host.shading()),
    ];
    light.forEach((c) => c.disable(!s.customLight));
    syncRange();
    return f;
  }
}

/**
 * Slider limits: [lo, hi] widened to multiples of a round step of about 1/1000 of the range, so
 * dragged values (lil-gui snaps them to steps counted from the minimum) are round numbers. No
 * explicit step is set on the sliders: lil-gui then keeps typed values exactly as typed.
 */
function outward(lo: number, hi: number): [number, number] {
  const range = hi - lo;
  if (!(range > 0)) return [lo, hi];
  const raw = range / 1000;
  const power = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((m) => m * power).find((x) => x >= raw)!;
  const clean = (v: number) => Number(v.toPrecision(12));
  return [clean(Math.floor(lo / step) * step), clean(Math.ceil(hi / step) * step)];
}

function clamp(v: number, lo: number, hi: number): number {
  return Math.min(Math.max(v, lo), hi);
}
