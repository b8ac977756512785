// The timeline under the view, shown only when the scene is a series of timesteps
// (Welcome.series): first / back / play / forward / last, a slider over the steps, the step's
// index, timestep and time, the speed, loop, "follow newest" (serve --follow only) and a note
// about the step (no baked AO). The decisions (which step, when) are view/playback.ts; this is
// their DOM. It tells the host when the requested step changed; the host sends SelectStep at
// the next animation frame, so a dragged slider sends at most one per frame.
import type { SeriesInfo, StepInfo } from '../protocol';
import { describeStep, MAX_SPEED, MIN_SPEED, Playback, type StepAction } from '../view/playback';
import { el } from './dom';

export interface TimelineHost {
  /** The requested step changed: send it. */
  changed(): void;
}

/** What the end-to-end tests read about the series (part of window.__vicinity). */
export interface SeriesStats {
  steps: number;
  requested: number;
  /** The step of the last StepShown (or the Welcome's). */
  confirmed: number;
  playing: boolean;
  loop: boolean;
  follow: boolean;
  stepsPerSecond: number;
  /** The note shown beside the steps ('' for none), e.g. "no baked AO for step 3". */
  note: string;
}

export class Timeline {
  readonly element: HTMLElement;
  private playback: Playback | null = null;
  private steps: StepInfo[] = [];
  private readonly slider = el('input', { type: 'range', class: 'step-slider', min: 0, max: 0, step: 1, value: 0, 'aria-label': 'Step' });
  private readonly label = el('span', { class: 'step-label' });
  private readonly playButton = el('button', { type: 'button', class: 'play', title: 'Play / pause (Space)' }, '▶');
  private readonly speed = el('input', { type: 'number', class: 'speed', min: MIN_SPEED, max: MAX_SPEED, step: 1, value: 5, 'aria-label': 'Steps per second' });
  private readonly loop = el('input', { type: 'checkbox', class: 'loop', checked: true });
  private readonly follow = el('input', { type: 'checkbox', class: 'follow' });
  private readonly followLabel: HTMLElement;
  private readonly note = el('span', { class: 'step-note' });
  private noteText = '';
  private loadFacts = '';

  constructor(
    parent: HTMLElement,
    private readonly host: TimelineHost,
  ) {
    const button = (cls: string, title: string, text: string, action: StepAction) =>
      el('button', { type: 'button', class: cls, title, onclick: () => this.act(action) }, text);
    this.playButton.addEventListener('click', () => this.act('play'));
    // Dragging the slider (or any step by hand) pauses play.
    this.slider.addEventListener('input', () =>
      this.change((p, now) => {
        p.pause();
        return p.select(Number(this.slider.value), now);
      }));
    // Each keystroke sets the speed; the field shows the clamped value once committed.
    this.speed.addEventListener('input', () => {
      if (this.playback && this.speed.value !== '') this.playback.stepsPerSecond = Number(this.speed.value);
    });
    this.speed.addEventListener('change', () => {
      if (this.playback) this.speed.value = String(this.playback.stepsPerSecond);
    });
    this.loop.addEventListener('change', () => {
      if (this.playback) this.playback.loop = this.loop.checked;
    });
    this.follow.addEventListener('change', () => this.change((p, now) => p.setFollow(this.follow.checked, now)));
    this.followLabel = el('label', { class: 'follow-newest', title: 'Jump to each step the simulation appends (serve --follow)' }, this.follow, 'follow newest');
    this.element = el('div', { class: 'timeline', role: 'group', 'aria-label': 'Timeline', hidden: true },
      button('first', 'First step (Home)', '«', 'firstStep'),
      button('back', 'Step back (← or ,)', '‹', 'stepBack'),
      this.playButton,
      button('forward', 'Step forward (→ or .)', '›', 'stepForward'),
      button('last', 'Last step (End)', '»', 'lastStep'),
      this.slider,
      this.label,
      el('label', { title: 'Steps per second while playing (slower when the render is slower)' }, this.speed, '/s'),
      el('label', {}, this.loop, 'loop'),
      this.followLabel,
      this.note,
    );
    parent.append(this.element);
  }

  /** A new scene: a series shows the timeline at its Welcome step; null hides it. */
  setSeries(series: SeriesInfo | null): void {
    this.element.hidden = series === null;
    this.element.parentElement?.classList.toggle('has-timeline', series !== null);
    this.setNote('');
    this.loadFacts = '';
    if (!series) {
      this.playback = null;
      this.steps = [];
      return;
    }
    this.steps = series.steps;
    const p = new Playback(series.steps.length, series.step);
    p.loop = this.loop.checked;
    p.stepsPerSecond = Number(this.speed.value);
    this.playback = p;
    // Follow newest only means something when the server follows the file (serve --follow).
    this.followLabel.hidden = !series.follow;
    this.render();
  }

  get active(): boolean {
    return this.playback !== null;
  }

  /** The step to ask the server for. */
  get requested(): number {
    return this.playback?.requested ?? 0;
  }

  /** The step the server last said it shows. */
  get confirmed(): number {
    return this.playback?.confirmed ?? 0;
  }

  /** A reconnect to the same series whose new session shows `step`: true when the requested step must be sent again. */
  resync(step: number): boolean {
    const again = this.playback?.resync(step) ?? false;
    this.render();
    return again;
  }

  /** A keyboard shortcut or a button. */
  act(action: StepAction): void {
    this.change((p, now) => {
      switch (action) {
        case 'play':
          return p.toggle(now);
        case 'stepBack':
          p.pause();
          return p.step(-1, now);
        case 'stepForward':
          p.pause();
          return p.step(+1, now);
        case 'firstStep':
          p.pause();
          return p.select(0, now);
        case 'lastStep':
          p.pause();
          return p.select(p.count - 1, now);
      }
    });
  }

  /** Once per animation frame: play's next step when it is due. */
  tick(now: number): void {
    const p = this.playback;
    if (!p?.playing) return;
    const asked = p.advance(now);
    if (asked) this.host.changed();
    if (asked || !p.playing) this.render();
  }

  frameDrawn(step: number): void {
    this.playback?.frameDrawn(step);
  }

  /** StepShown: the server shows `step` now, loaded in loadMs (0 when prefetched or shared). */
  stepShown(step: StepInfo, loadMs: number, prefetched: boolean): void {
    if (!this.playback) return;
    this.playback.shown(step.index);
    if (this.steps[step.index]) this.steps[step.index] = step;
    this.loadFacts = prefetched ? 'prefetched' : `loaded in ${loadMs.toFixed(0)} ms`;
    this.render();
  }

  /** SeriesSteps: the whole list now (serve --follow); following, the newest step is selected. */
  stepsChanged(steps: StepInfo[]): void {
    if (!this.playback) return;
    this.steps = steps;
    if (this.playback.setCount(steps.length, performance.now())) this.host.changed();
    this.render();
  }

  /** The requested step did not load: back to the step the server shows, play stopped. */
  failed(): void {
    this.playback?.failed();
    this.render();
  }

  /** A note about the step on screen ('' for none). */
  setNote(text: string): void {
    this.noteText = text;
    this.note.textContent = text;
    this.note.hidden = text === '';
  }

  stats(): SeriesStats | null {
    const p = this.playback;
    if (!p) return null;
    return {
      steps: p.count,
      requested: p.requested,
      confirmed: p.confirmed,
      playing: p.playing,
      loop: p.loop,
      follow: p.follow,
      stepsPerSecond: p.stepsPerSecond,
      note: this.noteText,
    };
  }

  dispose(): void {
    this.element.remove();
  }

  /** Runs a decision on the playback; when it selected a step the host sends it. */
  private change(decide: (p: Playback, now: number) => boolean): void {
    const p = this.playback;
    if (!p) return;
    if (decide(p, performance.now())) this.host.changed();
    this.render();
  }

  private render(): void {
    const p = this.playback;
    if (!p) return;
    const last = Math.max(p.count - 1, 0);
    this.slider.max = String(last);
    this.slider.disabled = p.count < 2;
    this.slider.value = String(p.requested);
    const step = this.steps[p.requested] ?? { index: p.requested, timestep: 0, count: 0, time: null };
    const loading = p.requested !== p.confirmed;
    this.label.textContent = describeStep(step, p.count) + (loading ? ' …' : '');
    this.label.title = `${step.count} particles${this.loadFacts && !loading ? `; ${this.loadFacts}` : ''}`;
    this.playButton.textContent = p.playing ? '▮▮' : '▶';
    this.playButton.setAttribute('aria-pressed', String(p.playing));
    this.playButton.disabled = p.count < 2;
    if (document.activeElement !== this.speed) this.speed.value = String(p.stepsPerSecond);
    this.loop.checked = p.loop;
    this.follow.checked = p.follow;
  }
}
