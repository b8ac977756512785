// The colour legend drawn over the view: the attribute's name, the colour bar of the current map
// and range, and ticks (decades on a log scale); for a categorical attribute (element, residue
// name), a swatch and the label of each category in the server's colours instead. A canvas of its
// own so snapshots can include it.
import { colormapAt, formatTick, linearTicks, logTicks } from './colormap';

export interface LegendCategory {
  label: string;
  /** CSS colour, '#rrggbb'. */
  color: string;
}

export interface LegendSpec {
  attribute: string;
  colormap: string;
  lo: number;
  hi: number;
  log: boolean;
  /** A categorical attribute's labels and their colours, 0xRRGGBB (Welcome.attributes[].labels / label_colors). */
  categories?: { labels: string[]; colors: number[] };
}

/** The first `max` labels with their colours (0xRRGGBB from the server) and how many were left out. */
export function legendCategories(labels: string[], colors: number[], max = 12): { shown: LegendCategory[]; more: number } {
  const shown = labels.slice(0, max).map((label, i) => ({
    label,
    color: `#${((colors[i] ?? 0x808080) & 0xffffff).toString(16).padStart(6, '0')}`,
  }));
  return { shown, more: Math.max(labels.length - max, 0) };
}

const COLUMNS = 3;
const ROW = 16;

const WIDTH = 260;
const HEIGHT = 58;
const BAR = { x: 12, y: 24, w: 236, h: 12 };

export class Legend {
  readonly canvas = document.createElement('canvas');

  constructor(parent: HTMLElement) {
    this.canvas.className = 'legend';
    this.canvas.style.width = `${WIDTH}px`;
    this.canvas.style.height = `${HEIGHT}px`;
    parent.append(this.canvas);
  }

  /** null hides the legend (one colour for every particle). */
  show(spec: LegendSpec | null): void {
    this.canvas.hidden = spec === null;
    if (spec) this.draw(spec);
  }

  dispose(): void {
    this.canvas.remove();
  }

  private draw(spec: LegendSpec): void {
    if (spec.categories) return this.drawCategories(spec.attribute, spec.categories);
    this.canvas.style.height = `${HEIGHT}px`;
    const dpr = Math.min(window.devicePixelRatio || 1, 3);
    this.canvas.width = Math.round(WIDTH * dpr);
    this.canvas.height = Math.round(HEIGHT * dpr);
    const g = this.canvas.getContext('2d')!;
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.clearRect(0, 0, WIDTH, HEIGHT);
    g.fillStyle = 'rgba(20, 22, 26, 0.72)';
    g.beginPath();
    g.roundRect(0, 0, WIDTH, HEIGHT, 6);
    g.fill();

    g.fillStyle = '#eee';
    g.font = '12px system-ui, sans-serif';
    g.textBaseline = 'top';
    g.fillText(spec.log ? `${spec.attribute} (log)` : spec.attribute, BAR.x, 6);

    const bar = g.createImageData(Math.round(BAR.w * dpr), 1);
    for (let x = 0; x < bar.width; x++) {
      const [r, gr, b] = colormapAt(spec.colormap, x / Math.max(bar.width - 1, 1));
      bar.data.set([r, gr, b, 255], x * 4);
    }
    // ImageData ignores the transform: stretch the one-pixel row over the bar's device pixels.
    const row = new OffscreenCanvas(bar.width, 1);
    row.getContext('2d')!.putImageData(bar, 0, 0);
    g.imageSmoothingEnabled = false;
    g.drawImage(row, BAR.x, BAR.y, BAR.w, BAR.h);

    const { lo, hi } = spec;
    const toT = spec.log && lo > 0 && hi > lo
      ? (v: number) => (Math.log(v) - Math.log(lo)) / (Math.log(hi) - Math.log(lo))
      : (v: number) => (hi > lo ? (v - lo) / (hi - lo) : 0);
    const ticks = spec.log ? logTicks(lo, hi, 5) : linearTicks(lo, hi, 5);
    g.strokeStyle = '#eee';
    g.lineWidth = 1;
    g.textAlign = 'center';
    g.font = '11px system-ui, sans-serif';
    let lastRight = -Infinity;
    for (const v of ticks) {
      const x = BAR.x + toT(v) * BAR.w;
      g.beginPath();
      g.moveTo(Math.round(x) + 0.5, BAR.y + BAR.h);
      g.lineTo(Math.round(x) + 0.5, BAR.y + BAR.h + 4);
      g.stroke();
      const label = formatTick(v);
      const half = g.measureText(label).width / 2;
      const cx = Math.min(Math.max(x, half + 2), WIDTH - half - 2);
      if (cx - half < lastRight + 4) continue; // skip labels that would overlap the previous one
      g.fillText(label, cx, BAR.y + BAR.h + 6);
      lastRight = cx + half;
    }
  }

  private drawCategories(attribute: string, categories: { labels: string[]; colors: number[] }): void {
    const { shown, more } = legendCategories(categories.labels, categories.colors);
    const rows = Math.ceil((shown.length + (more > 0 ? 1 : 0)) / COLUMNS);
    const height = 26 + rows * ROW;
    this.canvas.style.height = `${height}px`;
    const dpr = Math.min(window.devicePixelRatio || 1, 3);
    this.canvas.width = Math.round(WIDTH * dpr);
    this.canvas.height = Math.round(height * dpr);
    const g = this.canvas.getContext('2d')!;
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.clearRect(0, 0, WIDTH, height);
    g.fillStyle = 'rgba(20, 22, 26, 0.72)';
    g.beginPath();
    g.roundRect(0, 0, WIDTH, height, 6);
    g.fill();
    g.fillStyle = '#eee';
    g.font = '12px system-ui, sans-serif';
    g.textBaseline = 'top';
    g.fillText(attribute, BAR.x, 6);
    g.font = '11px system-ui, sans-serif';
    const column = (WIDTH - 2 * BAR.x) / COLUMNS;
    shown.forEach((c, i) => {
      const x = BAR.x + (i % COLUMNS) * column, y = 24 + Math.floor(i / COLUMNS) * ROW;
      g.fillStyle = c.color;
      g.fillRect(x, y, 10, 10);
      g.fillStyle = '#eee';
      g.fillText(c.label, x + 14, y - 1, column - 16);
    });
    if (more > 0) {
      const i = shown.length;
      g.fillText(`+${more} more`, BAR.x + (i % COLUMNS) * column, 23 + Math.floor(i / COLUMNS) * ROW);
    }
  }
}
