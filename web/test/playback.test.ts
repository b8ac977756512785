// The timeline's decisions: which step to ask for and when. Play advances only when the speed's
// interval has passed AND the frame of the step asked for has been drawn, so a slow render slows
// play instead of queueing requests. Time is passed in: nothing here waits.
import { describe, expect, it } from 'vitest';
import { describeStep, MAX_SPEED, MIN_SPEED, Playback } from '../src/view/playback';

/** Plays `p` for `ms` in 1 ms ticks, drawing a frame `renderMs` after each request; the steps asked for. */
function play(p: Playback, ms: number, renderMs: number, start = 0): number[] {
  const asked: number[] = [];
  let drawAt = start + renderMs;
  for (let t = start; t <= start + ms; t++) {
    if (t >= drawAt) p.frameDrawn(p.requested);
    if (p.advance(t)) {
      asked.push(p.requested);
      drawAt = t + renderMs;
    }
  }
  return asked;
}

describe('playback', () => {
  it('starts on the Welcome step and clamps selections to the series', () => {
    const p = new Playback(6, 2);
    expect(p.requested).toBe(2);
    expect(p.select(9, 0)).toBe(true);
    expect(p.requested).toBe(5);
    expect(p.select(5, 0)).toBe(false); // unchanged: nothing to send
    expect(p.select(-3, 0)).toBe(true);
    expect(p.requested).toBe(0);
    expect(new Playback(6, 40).requested).toBe(5);
  });

  it('steps back and forward and stops at the ends (only play wraps)', () => {
    const p = new Playback(3, 0);
    expect(p.step(-1, 0)).toBe(false);
    expect(p.step(+1, 0)).toBe(true);
    expect(p.step(+1, 0)).toBe(true);
    expect(p.requested).toBe(2);
    expect(p.step(+1, 0)).toBe(false);
    expect(p.requested).toBe(2);
  });

  it('advances at the chosen speed while the render keeps up', () => {
    const p = new Playback(100, 0);
    p.stepsPerSecond = 10;
    p.frameDrawn(0);
    p.play(0);
    // 10 steps/s with a 20 ms render: one step each 100 ms, the first at once.
    const asked = play(p, 1000, 20);
    expect(asked).toEqual([1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11]);
  });

  it('waits for the frame of the step asked for: a slow render slows play instead of queueing', () => {
    const p = new Playback(100, 0);
    p.stepsPerSecond = 30;
    p.frameDrawn(0);
    p.play(0);
    // 30 steps/s asked, but each frame takes 250 ms: 4 steps a second, never two requests in flight.
    const asked = play(p, 1000, 250);
    expect(asked).toEqual([1, 2, 3, 4, 5]);
    // Nothing advances while the frame is missing, however long the wait.
    const q = new Playback(10, 0);
    q.play(0);
    expect(q.advance(10_000)).toBe(false);
    q.frameDrawn(0);
    expect(q.advance(10_000)).toBe(true);
    expect(q.requested).toBe(1);
    expect(q.advance(20_000)).toBe(false); // step 1's frame has not come
  });

  it('counts only a frame of the step asked for, not one still in flight for an older step', () => {
    const p = new Playback(10, 0);
    p.frameDrawn(0);
    p.play(0);
    expect(p.advance(0)).toBe(true); // asks for 1
    p.frameDrawn(0); // a frame of step 0 that was already on its way
    expect(p.frameArrived).toBe(false);
    expect(p.advance(1000)).toBe(false);
    p.frameDrawn(1);
    expect(p.advance(1000)).toBe(true);
    expect(p.requested).toBe(2);
  });

  it('loops back to the first step, or stops at the last', () => {
    const looping = new Playback(3, 0);
    looping.stepsPerSecond = 30;
    looping.frameDrawn(0);
    looping.play(0);
    expect(play(looping, 400, 1)).toEqual([1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 0]);
    expect(looping.playing).toBe(true);

    const once = new Playback(3, 0);
    once.loop = false;
    once.stepsPerSecond = 30;
    once.frameDrawn(0);
    once.play(0);
    expect(play(once, 400, 1)).toEqual([1, 2]);
    expect(once.playing).toBe(false);
    expect(once.requested).toBe(2);
    // Play at the end without loop starts again from the first step.
    expect(once.play(500)).toBe(true);
    expect(once.requested).toBe(0);
    expect(once.playing).toBe(true);
  });

  it('toggles play and pause; a single step does not play', () => {
    const p = new Playback(4, 0);
    p.toggle(0);
    expect(p.playing).toBe(true);
    p.toggle(0);
    expect(p.playing).toBe(false);
    const single = new Playback(1, 0);
    single.toggle(0);
    expect(single.playing).toBe(false);
  });

  it('keeps the speed within 1..30 steps per second', () => {
    const p = new Playback(4, 0);
    p.stepsPerSecond = 100;
    expect(p.stepsPerSecond).toBe(MAX_SPEED);
    p.stepsPerSecond = 0;
    expect(p.stepsPerSecond).toBe(MIN_SPEED);
    p.stepsPerSecond = Number.NaN;
    expect(p.stepsPerSecond).toBe(MIN_SPEED);
  });

  it('follows the newest step while "follow newest" is on, until the user picks another', () => {
    const p = new Playback(3, 0);
    expect(p.setFollow(true, 0)).toBe(true);
    expect(p.requested).toBe(2);
    expect(p.setCount(4, 10)).toBe(true); // a step was appended
    expect(p.requested).toBe(3);
    expect(p.follow).toBe(true);
    expect(p.select(3, 20)).toBe(false); // the newest: still following
    expect(p.follow).toBe(true);
    p.select(1, 30);
    expect(p.follow).toBe(false);
    expect(p.setCount(5, 40)).toBe(false);
    expect(p.requested).toBe(1);
    // Play leaves follow mode, and turning follow on stops play.
    p.setFollow(true, 50);
    p.play(60);
    expect(p.follow).toBe(false);
    p.setFollow(true, 70);
    expect(p.playing).toBe(false);
  });

  it('a step asked for while its frame is already on screen needs no new frame (the server sends none)', () => {
    const p = new Playback(6, 2);
    p.frameDrawn(2);
    p.select(3, 0);
    p.select(2, 0); // back before the server showed 3: it answers StepShown(2) and no frame
    expect(p.frameArrived).toBe(false);
    p.shown(2);
    expect(p.frameArrived).toBe(true);
    p.play(0);
    expect(p.advance(1000)).toBe(true);
    // A StepShown of a new step waits for that step's frame.
    p.shown(3);
    expect(p.frameArrived).toBe(false);
  });

  it('a step list that shrank below the requested step selects its last', () => {
    const p = new Playback(6, 5);
    expect(p.setCount(4, 0)).toBe(true);
    expect(p.requested).toBe(3);
  });

  it('a step that fails to load goes back to the step the server shows and stops play', () => {
    const p = new Playback(6, 0);
    p.frameDrawn(0);
    p.shown(0);
    p.play(0);
    expect(p.advance(0)).toBe(true);
    p.shown(1);
    p.frameDrawn(1);
    expect(p.advance(1000)).toBe(true); // asks for 2, which fails
    p.failed();
    expect(p.requested).toBe(1);
    expect(p.playing).toBe(false);
  });

  it('after a reconnect, sends the requested step again when the new session shows another', () => {
    const p = new Playback(6, 0);
    p.select(4, 0);
    p.frameDrawn(4);
    expect(p.resync(0)).toBe(true);
    expect(p.frameArrived).toBe(false);
    expect(p.confirmed).toBe(0);
    expect(p.resync(4)).toBe(false);
  });
});

describe('step label', () => {
  it('names the 0-based index, the range, the timestep and the time when the file has one', () => {
    expect(describeStep({ index: 2, timestep: 200, time: null }, 6)).toBe('step 2 (0–5) · timestep 200');
    expect(describeStep({ index: 0, timestep: 0, time: 0.1 + 0.2 }, 1)).toBe('step 0 (0–0) · timestep 0 · t 0.3');
  });
});
