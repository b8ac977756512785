// The numbers in the view's corner: fps, motion-to-photon latency, bandwidth, bytes per frame,
// the server's render and encode time plus our decode time, and how far the vicinity shading
// of the view has come (baked, or the live bake's share of visible pixels). Rates are over the
// last second.
import { type AoState, describeAo } from './aoState';
export interface FrameSample {
  at: number; // performance.now() when drawn
  bytes: number; // Frame (+ EdgeOverlay) message bytes
  renderMs: number;
  encodeMs: number;
  decodeMs: number;
  width: number;
  height: number;
  reduce: number;
  final: boolean;
}

const WINDOW_MS = 1000;

export class Hud {
  readonly element = document.createElement('div');
  private samples: FrameSample[] = [];
  /** The last frame drawn, shown after it leaves the one-second window (a resting view). */
  private last: FrameSample | null = null;
  private latencyMs: number | null = null;
  private bytesAt: { at: number; total: number }[] = [];
  private ao: AoState = { kind: 'off' };

  constructor(parent: HTMLElement) {
    this.element.className = 'hud';
    parent.append(this.element);
  }

  frame(sample: FrameSample): void {
    this.samples.push(sample);
    this.last = sample;
  }

  /** What the last frame's AO was (App derives it from the Frame and the session's textures). */
  setAo(ao: AoState): void {
    this.ao = ao;
  }

  latency(ms: number): void {
    this.latencyMs = ms;
  }

  get lastLatencyMs(): number | null {
    return this.latencyMs;
  }

  /** Called once per animation frame with the connection's running byte count. */
  update(now: number, totalBytes: number): void {
    this.samples = this.samples.filter((s) => now - s.at <= WINDOW_MS);
    this.bytesAt.push({ at: now, total: totalBytes });
    while (this.bytesAt.length > 2 && now - this.bytesAt[1]!.at >= WINDOW_MS) this.bytesAt.shift();
    if (this.element.hidden) return;
    const first = this.bytesAt[0]!;
    const seconds = Math.max((now - first.at) / 1000, 1e-3);
    const bandwidth = (totalBytes - first.total) / seconds;
    const last = this.last;
    const rows: [string, string][] = [
      ['fps', String(this.samples.length)],
      ['latency', this.latencyMs === null ? '-' : `${this.latencyMs.toFixed(0)} ms`],
      ['bandwidth', `${formatBytes(bandwidth)}/s`],
      ['frame', last ? `${formatBytes(last.bytes)} ${last.width}x${last.height}${last.reduce > 1 ? ' draft' : ''}` : '-'],
      ['render', last ? `${last.renderMs.toFixed(1)} ms` : '-'],
      ['encode', last ? `${last.encodeMs.toFixed(1)} ms` : '-'],
      ['decode', last ? `${last.decodeMs.toFixed(1)} ms` : '-'],
      ['ao', describeAo(this.ao)],
    ];
    const text = rows.map(([k, v]) => `${k.padEnd(9)} ${v}`).join('\n');
    if (this.element.textContent !== text) this.element.textContent = text;
  }

  toggle(): void {
    this.element.hidden = !this.element.hidden;
  }

  dispose(): void {
    this.element.remove();
  }
}

export function formatBytes(n: number): string {
  if (n >= 1e6) return `${(n / 1e6).toFixed(2)} MB`;
  if (n >= 1e3) return `${(n / 1e3).toFixed(1)} kB`;
  return `${n.toFixed(0)} B`;
}
