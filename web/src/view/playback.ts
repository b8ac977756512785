// Which step of a series the viewer asks for, and when: the timeline's decisions as pure logic
// (no DOM, no timers: the caller passes the time), so they are unit-tested exactly.
//
// Play is flow-controlled. It advances to the next step only when the chosen speed's interval
// has passed since the last step was asked for AND a frame of that step has been drawn
// (Frame.step == requested). A render slower than the speed therefore slows play down instead
// of queueing requests the server would drop (a newer SelectStep replaces a pending one), and
// every step played is seen.

/** What the timeline's buttons and keys ask for. */
export type StepAction = 'stepBack' | 'stepForward' | 'play' | 'firstStep' | 'lastStep';

export const MIN_SPEED = 1;
export const MAX_SPEED = 30;

export class Playback {
  private stepCount: number;
  private requestedStep: number;
  /** The step the server last confirmed (StepShown, or Welcome.series.step): it stays there when a request fails. */
  private confirmedStep: number;
  /** A frame of requestedStep has been drawn. */
  private arrived = false;
  /** The step of the frame on screen (-1: none yet). */
  private drawnStep = -1;
  /** When requestedStep was asked for (ms, the caller's clock). */
  private requestedAt = -Infinity;
  private speed = 5;
  playing = false;
  loop = true;
  /** Follow newest (serve --follow): every change of the step list jumps to its last step. */
  follow = false;

  constructor(count: number, step: number) {
    this.stepCount = Math.max(count, 0);
    this.requestedStep = this.clamp(step);
    this.confirmedStep = this.requestedStep;
  }

  get count(): number {
    return this.stepCount;
  }

  /** The step the viewer wants shown (the last one asked for). */
  get requested(): number {
    return this.requestedStep;
  }

  /** The step the server last confirmed it shows. */
  get confirmed(): number {
    return this.confirmedStep;
  }

  /** A frame of the requested step has been drawn. */
  get frameArrived(): boolean {
    return this.arrived;
  }

  get stepsPerSecond(): number {
    return this.speed;
  }

  set stepsPerSecond(value: number) {
    this.speed = Number.isFinite(value) ? Math.min(Math.max(value, MIN_SPEED), MAX_SPEED) : this.speed;
  }

  /**
   * The user asks for step k (slider, buttons, keys): clamped to the series. True when the
   * requested step changed (the caller sends SelectStep). Choosing any step but the newest ends
   * "follow newest".
   */
  select(k: number, now: number): boolean {
    const step = this.clamp(k);
    if (step !== this.stepCount - 1) this.follow = false;
    return this.request(step, now);
  }

  /** One step back (-1) or forward (+1), stopping at the ends (only play wraps around). */
  step(delta: number, now: number): boolean {
    return this.select(this.requestedStep + delta, now);
  }

  /** Play from here; at the last step without loop, play starts again from the first. True when that selected a step. */
  play(now: number): boolean {
    if (this.stepCount < 2) return false;
    this.playing = true;
    this.follow = false;
    if (!this.loop && this.requestedStep === this.stepCount - 1) return this.request(0, now);
    return false;
  }

  pause(): void {
    this.playing = false;
  }

  /** Space: play or pause. True when it selected a step. */
  toggle(now: number): boolean {
    if (this.playing) {
      this.pause();
      return false;
    }
    return this.play(now);
  }

  /** "Follow newest" turned on or off: on jumps to the newest step (and stops play). True when that selected a step. */
  setFollow(on: boolean, now: number): boolean {
    this.follow = on;
    if (!on) return false;
    this.playing = false;
    return this.request(this.stepCount - 1, now);
  }

  /** A frame showing `step` was drawn. */
  frameDrawn(step: number): void {
    this.drawnStep = step;
    if (step === this.requestedStep) this.arrived = true;
  }

  /**
   * The server shows `step` now (StepShown). Asked for the step it already showed (say, the
   * slider went away and back before the server answered), it sends no new frame: the frame on
   * screen is that step's, so play does not wait for one.
   */
  shown(step: number): void {
    this.confirmedStep = step;
    if (step === this.requestedStep && step === this.drawnStep) this.arrived = true;
  }

  /**
   * The requested step did not load (Error on select_step.index): the session stays on the
   * step it showed, so the viewer goes back to it and play stops rather than retrying.
   */
  failed(): void {
    this.playing = false;
    this.requestedStep = this.confirmedStep;
    this.arrived = true;
  }

  /**
   * The step list changed (SeriesSteps, serve --follow): following jumps to the newest step; a
   * list that shrank below the requested step selects its last. True when a step was selected.
   */
  setCount(count: number, now: number): boolean {
    this.stepCount = Math.max(count, 0);
    this.confirmedStep = this.clamp(this.confirmedStep);
    if (this.follow) return this.request(this.stepCount - 1, now);
    if (this.requestedStep >= this.stepCount) return this.request(this.stepCount - 1, now);
    return false;
  }

  /** A new session of the same series (reconnect) shows `step`: true when the requested step must be sent again. */
  resync(step: number): boolean {
    this.confirmedStep = this.clamp(step);
    if (this.requestedStep === this.confirmedStep) return false;
    this.arrived = false;
    return true;
  }

  /**
   * Called once per animation frame while the page runs: when playing and both the interval
   * and the frame of the requested step are there, asks for the next step (true) or, at the end
   * without loop, stops.
   */
  advance(now: number): boolean {
    if (!this.playing || !this.arrived || now - this.requestedAt < 1000 / this.speed) return false;
    const next = this.next();
    if (next === null) {
      this.playing = false;
      return false;
    }
    return this.request(next, now);
  }

  /** The step play goes to after the requested one: the next, or the first when looping; null at the end. */
  private next(): number | null {
    if (this.requestedStep + 1 < this.stepCount) return this.requestedStep + 1;
    return this.loop && this.stepCount > 1 ? 0 : null;
  }

  private request(step: number, now: number): boolean {
    if (step < 0 || step === this.requestedStep) return false;
    this.requestedStep = step;
    this.requestedAt = now;
    this.arrived = false;
    return true;
  }

  private clamp(k: number): number {
    if (this.stepCount === 0) return 0;
    return Math.min(Math.max(Math.trunc(k), 0), this.stepCount - 1);
  }
}

/** The timeline's words for a step: "step 2 (0–5) · timestep 200 · t 0.25" (0-based, as --step and REST count). */
export function describeStep(step: { index: number; timestep: number; time: number | null }, count: number): string {
  const parts = [`step ${step.index} (0–${Math.max(count - 1, 0)})`, `timestep ${step.timestep}`];
  if (step.time !== null) parts.push(`t ${Number(step.time.toPrecision(6))}`);
  return parts.join(' · ');
}
