// Puts decoded frames and edge overlays on screen in the right pairs, and measures what the HUD
// shows about them: motion-to-photon latency (from a camera seq's send to the drawing of the frame
// that echoes it) and bytes per frame. Main thread; fed by the FrameDecoder's events.
import { Codec, type Frame } from '../protocol';
import type { DecodedFrame, DecodedOverlay } from '../stream/FrameDecoder';
import type { Hud } from './Hud';
import type { View } from './View';

/** How long a decoded frame waits for its edge overlay before it is drawn alone. */
const OVERLAY_WAIT_MS = 250;

/** What the end-to-end tests read about drawing (part of window.__vicinity). */
export interface DrawStats {
  framesDrawn: number;
  overlaysDrawn: number;
  latencyMs: number | null;
  /** step: the series step it shows (Frame.step; 0 for a single scene). */
  lastFrame: { id: number; reduce: number; final: boolean; step: number } | null;
  /** Frames drawn per payload codec. */
  codecs: { zstd: number; jpeg: number };
}

export class FramePresenter {
  private pending: { decoded: DecodedFrame; timer: ReturnType<typeof setTimeout> } | null = null;
  private shownFrameId = -1n;
  /** performance.now() at which each camera seq was sent, until a frame showing it is drawn. */
  private readonly sentAt = new Map<number, number>();
  /** Message bytes of each frame (its Frame and EdgeOverlay) not yet drawn. */
  private readonly frameBytes = new Map<bigint, number>();

  constructor(
    private readonly view: View,
    private readonly hud: Hud,
    private readonly stats: DrawStats,
    /** Whether the server was asked for edges, i.e. an overlay follows each frame. */
    private readonly edgesOn: () => boolean,
    /** A frame is on screen (the timeline's play waits for its step's). */
    private readonly drawn: (frame: Frame) => void = () => {},
  ) {}

  cameraSent(seq: number): void {
    this.sentAt.set(seq, performance.now());
  }

  /** A Frame or EdgeOverlay message of `bytes` arrived for frame `frameId`. */
  received(frameId: bigint, bytes: number): void {
    this.frameBytes.set(frameId, (this.frameBytes.get(frameId) ?? 0) + bytes);
  }

  frameDecoded(d: DecodedFrame): void {
    if (this.pending) {
      clearTimeout(this.pending.timer);
      this.draw(this.pending.decoded, false);
      this.pending = null;
    }
    if (!this.edgesOn()) return this.draw(d, false);
    // Edges are on: the overlay follows this frame; drawing both together avoids a flash of the
    // previous view's edges over the new picture.
    const timer = setTimeout(() => {
      if (this.pending?.decoded !== d) return;
      this.pending = null;
      this.draw(d, true);
    }, OVERLAY_WAIT_MS);
    this.pending = { decoded: d, timer };
  }

  overlayDecoded(d: DecodedOverlay): void {
    const id = d.overlay.frameId;
    if (this.pending && this.pending.decoded.frame.frameId === id) {
      clearTimeout(this.pending.timer);
      this.draw(this.pending.decoded, true);
      this.pending = null;
    } else if (id !== this.shownFrameId) {
      d.bitmap.close();
      return; // for a frame that was replaced before it was shown
    }
    // A threshold-only change lands here directly: a new overlay over the frame on screen.
    const canvas = this.view.frameCanvas;
    this.view.drawOverlay(d.bitmap, d.mask, canvas.width, canvas.height);
    this.stats.overlaysDrawn++;
  }

  dispose(): void {
    if (this.pending) {
      clearTimeout(this.pending.timer);
      this.pending.decoded.bitmap.close();
    }
    this.pending = null;
  }

  private draw(d: DecodedFrame, keepOverlay: boolean): void {
    const f = d.frame;
    const reduce = Math.max(f.reduce, 1);
    this.view.drawFrame(d.bitmap, f.width * reduce, f.height * reduce);
    if (!keepOverlay) this.view.clearOverlay();
    this.shownFrameId = f.frameId;

    const now = performance.now();
    const seq = Number(f.cameraSeq);
    const sent = this.sentAt.get(seq);
    if (sent !== undefined) {
      this.hud.latency(now - sent);
      this.stats.latencyMs = now - sent;
    }
    for (const s of this.sentAt.keys()) if (s <= seq) this.sentAt.delete(s);
    const bytes = this.frameBytes.get(f.frameId) ?? 0;
    for (const id of this.frameBytes.keys()) if (id <= f.frameId) this.frameBytes.delete(id);

    const t = f.timings;
    this.hud.frame({
      at: now,
      bytes,
      renderMs: t?.renderMs ?? 0,
      encodeMs: t?.encodeMs ?? 0,
      decodeMs: d.decodeMs,
      width: f.width,
      height: f.height,
      reduce,
      final: f.final,
    });
    this.stats.framesDrawn++;
    this.stats.codecs[f.codec === Codec.JPEG ? 'jpeg' : 'zstd']++;
    this.stats.lastFrame = { id: Number(f.frameId), reduce, final: f.final, step: f.step };
    this.drawn(f);
  }
}
