// Bake jobs over REST: a form for the main parameters, submitted for the current scene and crop;
// the job list with live progress (ServerMessage.bake_progress pushes, and polling GET /bakes
// while a job is active in case pushes are not flowing); cancel; "use" for a finished bake of
// this scene; and the notice, with a one-click re-bake, when the view's crop is not the crop the
// textures in use were baked for (the 2004 method bakes per crop). Above the jobs, the server's
// live bake of the view's crop (docs/LIVE_AO.md): the form starts with its parameters, so "Save as
// bake" names the same bake, and is answered at once (an existing done job) once it converged.
import type { BakeProgress, LiveAoSummary } from '../protocol';
import { type AoState, percent } from '../view/aoState';
import { type Bake, type BakeParams, RestClient, RestError } from '../rest';
import { shortCrop } from '../crop';
import { el } from './dom';

export interface BakesPanelHost {
  sceneId(): string | null;
  /** The view's crop: as the REST API spells it, and its canonical description. */
  crop(): { json: Record<string, unknown>; canonical: string };
  use(bakeId: string): void;
}

const POLL_MS = 2000;
const ACTIVE = new Set(['queued', 'running']);

export class BakesPanel {
  readonly element = el('div', { class: 'bakes' });
  private readonly form: { resolution: HTMLInputElement; samples: HTMLInputElement; probe: HTMLInputElement; light: HTMLInputElement };
  private readonly list = el('ul', { class: 'jobs' });
  private readonly notice = el('div', { class: 'notice', hidden: true });
  private readonly message = el('div', { class: 'message' });
  private readonly jobs = new Map<string, Bake>();
  private pollTimer: ReturnType<typeof setInterval> | null = null;
  private available = true;
  private textures: { crop: string; bakeId: string } | null = null;
  private readonly liveRow = el('div', { class: 'live-bake', hidden: true });
  private liveAo: AoState = { kind: 'off' };
  private liveSeed = 0;
  private liveMaxDistance: number | null = null;

  constructor(
    private readonly rest: RestClient,
    private readonly host: BakesPanelHost,
  ) {
    const number = (name: string, value: number, min: number, max: number) =>
      el('input', { type: 'number', name, value, min, max, step: 1, 'aria-label': name });
    this.form = {
      resolution: number('resolution', 16, 1, 256),
      samples: number('samples', 49, 1, 4096),
      probe: number('hidden probe', 0, 0, 256),
      light: el('input', { type: 'checkbox', name: 'light', 'aria-label': 'baked light' }),
    };
    const row = (label: string, input: HTMLElement) => el('label', {}, el('span', {}, label), input);
    this.element.append(
      el('div', { class: 'form' },
        row('resolution', this.form.resolution),
        row('samples', this.form.samples),
        row('hidden probe', this.form.probe),
        row('baked light', this.form.light),
        el('button', { type: 'button', class: 'submit', onclick: () => void this.submit() }, 'Bake this crop')),
      this.liveRow,
      this.notice,
      this.message,
      this.list,
    );
    void this.refresh();
  }

  /** A push from the WebSocket: update (or add) that job's row. */
  progress(p: BakeProgress): void {
    const known = this.jobs.get(p.id);
    this.jobs.set(p.id, {
      ...known,
      id: p.id,
      scene: p.scene,
      crop: p.crop,
      state: p.state as Bake['state'],
      progress: p.progress,
      particles_done: Number(p.particlesDone),
      rays: Number(p.rays),
      rays_per_second: p.raysPerSecond,
      eta_s: p.etaS >= 0 ? p.etaS : null,
      error: p.error,
    });
    this.render();
  }

  /** What the server's live bakes bake (Welcome.live_ao): the form's defaults, so a saved bake is the same. */
  setLiveDefaults(live: LiveAoSummary | undefined): void {
    if (!live?.enabled) return;
    this.form.resolution.value = String(live.resolution);
    this.form.samples.value = String(live.samples);
    this.form.probe.value = String(live.hiddenProbe);
    this.liveSeed = Number(live.seed);
    this.liveMaxDistance = live.maxDistance > 0 ? live.maxDistance : null;
  }

  /** The last frame's AO; a live bake of the view's crop gets its row. */
  setLive(ao: AoState): void {
    this.liveAo = ao;
    this.renderLive();
  }

  /** The textures the session shades with now (null: none), to compare with the view's crop. */
  setTextures(textures: { crop: string; bakeId: string } | null): void {
    this.textures = textures;
    this.render();
  }

  /** The view's crop or scene changed. */
  update(): void {
    this.render();
  }

  dispose(): void {
    if (this.pollTimer) clearInterval(this.pollTimer);
    this.element.remove();
  }

  private params(): BakeParams {
    const int = (input: HTMLInputElement, fallback: number) => {
      const v = Math.round(Number(input.value));
      return Number.isFinite(v) ? v : fallback;
    };
    return {
      resolution: int(this.form.resolution, 16),
      samples: int(this.form.samples, 49),
      hidden_probe: int(this.form.probe, 0),
      ...(this.liveSeed !== 0 ? { seed: this.liveSeed } : {}),
      ...(this.liveMaxDistance !== null ? { max_distance: this.liveMaxDistance } : {}),
      // The renderer's default light comes from the camera's upper left; a baked light needs a
      // world direction, and from above is the one that reads well on most scenes.
      light: this.form.light.checked ? { direction: [0.3, 0.4, 1], intensity: 1 } : null,
    };
  }

  private async submit(): Promise<void> {
    const scene = this.host.sceneId();
    if (!scene) return;
    try {
      const bake = await this.rest.submitBake(scene, this.host.crop().json, this.params());
      this.jobs.set(bake.id, bake);
      this.say(bake.existing ? `An identical bake exists (${bake.id.slice(0, 8)}, ${bake.state}).` : `Bake ${bake.id.slice(0, 8)} queued.`);
      this.render();
      this.ensurePolling();
    } catch (error) {
      this.say(error instanceof RestError ? `Bake refused: ${error.message}` : `Bake failed: ${String(error)}`);
    }
  }

  private async cancel(id: string): Promise<void> {
    try {
      this.jobs.set(id, await this.rest.cancelBake(id));
      this.render();
    } catch (error) {
      this.say(`Cancel refused: ${error instanceof Error ? error.message : String(error)}`);
    }
  }

  private async refresh(): Promise<void> {
    try {
      const { bakes } = await this.rest.bakes();
      for (const bake of bakes) this.jobs.set(bake.id, bake);
      this.available = true;
    } catch (error) {
      // A server without the REST API (404): the panel says so instead of showing a form.
      this.available = !(error instanceof RestError && error.status === 404);
      if (this.available) this.say(`Could not list bakes: ${error instanceof Error ? error.message : String(error)}`);
    }
    this.render();
    this.ensurePolling();
  }

  private ensurePolling(): void {
    const active = [...this.jobs.values()].some((j) => ACTIVE.has(j.state));
    if (active && !this.pollTimer) this.pollTimer = setInterval(() => void this.refresh(), POLL_MS);
    if (!active && this.pollTimer) {
      clearInterval(this.pollTimer);
      this.pollTimer = null;
    }
  }

  private say(text: string): void {
    this.message.textContent = text;
  }

  private render(): void {
    this.element.classList.toggle('unavailable', !this.available);
    if (!this.available) {
      this.say('This server has no bake API (/api/v1).');
      this.list.replaceChildren();
      this.notice.hidden = true;
      return;
    }
    const view = this.host.crop().canonical;
    const mismatch = this.textures !== null && this.textures.crop !== view;
    this.notice.hidden = !mismatch;
    if (mismatch) {
      this.notice.replaceChildren(
        el('p', { title: `textures: ${this.textures!.crop}\nview: ${view}` },
          `The textures were baked for crop “${shortCrop(this.textures!.crop)}”; this view's crop is “${shortCrop(view)}”, ` +
            (this.liveAo.kind === 'live' && this.liveAo.state !== 'unavailable' ? 'so the server bakes this crop live.' : 'so AO is off.')),
        el('button', { type: 'button', class: 'rebake', onclick: () => void this.submit() }, 'Re-bake for this crop'),
      );
    }
    const scene = this.host.sceneId();
    const rows = [...this.jobs.values()].reverse().map((job) => this.row(job, scene, view));
    this.list.replaceChildren(...rows);
    this.ensurePolling();
  }

  private renderLive(): void {
    const ao = this.liveAo;
    this.liveRow.hidden = ao.kind !== 'live';
    if (ao.kind !== 'live') return;
    this.liveRow.dataset.state = ao.state;
    const facts =
      ao.state === 'unavailable'
        ? [ao.message]
        : ao.state === 'converged'
          ? [`converged in ${formatSeconds(ao.seconds)}`, savedFact(ao.bakeId, ao.message)]
          : [
              `view ${percent(ao.visible)}`,
              `crop ${percent(ao.particles > 0 ? ao.converged / ao.particles : 0)}`,
              ...(ao.reused > 0 ? [`${ao.reused} reused`] : []),
              ...(ao.provisional > 0 ? [`${ao.provisional} stand-ins`] : []),
              formatSeconds(ao.seconds),
            ];
    const cropShare = ao.particles > 0 ? ao.converged / ao.particles : 0;
    this.liveRow.replaceChildren(
      el('div', { class: 'job-head' },
        el('strong', {}, 'live'),
        el('span', { class: 'crop' }, 'this crop'),
        ...(ao.state === 'baking' || ao.state === 'starting'
          ? [el('button', { type: 'button', class: 'save', onclick: () => void this.submit() }, 'Save as bake')]
          : [])),
      el('progress', { max: 100, value: ao.state === 'converged' ? 100 : Math.floor(cropShare * 100) }),
      el('div', { class: 'facts' }, [ao.state, ...facts].join(' · ')));
  }

  private row(job: Bake, scene: string | null, view: string): HTMLLIElement {
    const pct = Math.round(Math.min(Math.max(job.progress, 0), 1) * 100);
    const facts: string[] = [job.state];
    if (job.state === 'running') {
      facts.push(`${pct}%`);
      if (job.eta_s !== null) facts.push(`ETA ${formatSeconds(job.eta_s)}`);
      if (job.rays_per_second > 0) facts.push(`${(job.rays_per_second / 1e6).toFixed(1)} Mrays/s`);
    }
    if (job.error) facts.push(job.error);
    const inUse = this.textures?.bakeId === job.id;
    const actions: HTMLElement[] = [];
    if (ACTIVE.has(job.state)) actions.push(el('button', { type: 'button', class: 'cancel', onclick: () => void this.cancel(job.id) }, 'Cancel'));
    if (job.state === 'done' && job.scene === scene)
      actions.push(el('button', { type: 'button', class: 'use', disabled: inUse, onclick: () => this.host.use(job.id) }, inUse ? 'In use' : 'Use'));
    const bar = el('progress', { max: 100, value: job.state === 'done' ? 100 : pct });
    return el('li', { class: `job ${job.state}`, 'data-id': job.id, 'data-state': job.state },
      el('div', { class: 'job-head' },
        el('code', {}, job.id.slice(0, 8)),
        el('span', { class: 'crop', title: job.crop }, job.crop === view ? 'this crop' : shortCrop(job.crop)),
        ...actions),
      bar,
      el('div', { class: 'facts' }, facts.join(' · ')));
  }
}

function formatSeconds(s: number): string {
  if (s < 60) return `${Math.ceil(s)} s`;
  return `${Math.floor(s / 60)} min ${Math.round(s % 60)} s`;
}

// A converged live bake's file: being written (the server's message says so), written as a job,
// or why it was not.
function savedFact(bakeId: string, message: string): string {
  if (message) return message;
  return bakeId ? `saved as ${bakeId.slice(0, 8)}` : 'not saved (no state directory)';
}
