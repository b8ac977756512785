// The viewer: one session over the WebSocket, wired to the view, the input, the panels and the
// decode worker. It owns the session state the server should have (camera, crop, edges,
// shading, a series' step) and sends what changed at most once per animation frame; after a
// reconnect it sends all of it again, so a restarted server shows the same view.
import { type Bounds, type CameraState, OrbitCamera } from './camera';
import { ALL, type CropState, cropToJson, describeCrop, parseCrop, shortCrop } from './crop';
import {
  Codec,
  decodeServer,
  encodeClient,
  fromVec,
  type Outgoing,
  type ServerMessage,
  type LiveAo,
  type SeriesInfo,
  type SeriesStepsInfo,
  type StepShownInfo,
  type Welcome,
  seriesOf,
  seriesStepsOf,
  stepShownOf,
} from './protocol';
import { RestClient } from './rest';
import { Connection, type ConnectionState } from './stream/Connection';
import { FrameDecoder } from './stream/FrameDecoder';
import { BakesPanel } from './ui/BakesPanel';
import { Controls } from './ui/Controls';
import { el } from './ui/dom';
import { ScenesPanel } from './ui/ScenesPanel';
import { Timeline } from './ui/Timeline';
import { CameraInput, SHORTCUTS, type ShortcutAction } from './view/CameraInput';
import { Hud } from './view/Hud';
import { FramePresenter } from './view/FramePresenter';
import { aoOfFrame } from './view/aoState';
import { type UpAxis, axisView, saveUpAxis, savedUpAxis, withUp } from './view/viewPresets';
import { download, snapshotPng } from './view/snapshot';
import { View } from './view/View';
import { newViewerStats, recordStepShown, type ViewerStats } from './viewerStats';

type Dirty = { camera: boolean; crop: boolean; edges: boolean; shading: boolean; quality: boolean; step: boolean };
const CLEAN: Dirty = { camera: false, crop: false, edges: false, shading: false, quality: false, step: false };

export class App {
  private readonly connection: Connection;
  private readonly decoder: FrameDecoder;
  private readonly presenter: FramePresenter;
  private readonly view: View;
  private readonly hud: Hud;
  private readonly controls: Controls;
  private readonly bakes: BakesPanel;
  private readonly scenes: ScenesPanel;
  private readonly timeline: Timeline;
  private readonly status: HTMLElement;
  private readonly notice: HTMLElement;
  private input: CameraInput | null = null;
  private camera: OrbitCamera | null = null;
  private defaultCamera: CameraState | null = null;
  private bounds: Bounds = { min: [0, 0, 0], max: [1, 1, 1] };
  private sceneKey = '';
  private welcome: Welcome | null = null;
  /** The scene is a series of timesteps (Welcome.series), else null. */
  private series: SeriesInfo | null = null;
  /** The step's scene id ("<series>@<k>"): bakes submitted from the panel bake the step shown. */
  private stepSceneId = '';
  /** The step shown has baked textures (StepShown.textures.available). */
  private stepHasTextures = false;
  /** The socket reopened: the next Welcome starts a fresh server session that needs our state. */
  private needState = false;
  private dirty: Dirty = { ...CLEAN };
  private seq = 0;
  private sentCrop: CropState = ALL;
  /** UseTextures sent: turn AO on when the server confirms these textures. */
  private aoOnTextures: string | null = null;
  private noticeTimer: ReturnType<typeof setTimeout> | null = null;
  private rafId = 0;
  /** The codec asked for drafts while the camera moves: ?codec=jpeg for slow links, else lossless. */
  private readonly draftCodec: Codec;
  private readonly stats: ViewerStats = newViewerStats();

  constructor(root: HTMLElement, location: Location) {
    const params = new URLSearchParams(location.search);
    const token = params.get('token');
    this.draftCodec = params.get('codec') === 'jpeg' ? Codec.JPEG : Codec.ZSTD_RGB;
    const wsUrl = new URL('ws', location.href);
    wsUrl.protocol = location.protocol === 'https:' ? 'wss:' : 'ws:';
    if (token) wsUrl.searchParams.set('token', token);
    const rest = new RestClient(new URL('api/v1/', location.href), token);

    const viewElement = el('div', { class: 'view' });
    const side = el('aside', { class: 'side' });
    this.status = el('div', { class: 'status', 'data-state': 'connecting', role: 'status' }, 'connecting…');
    this.notice = el('div', { class: 'notice-bar', hidden: true, role: 'alert' });
    const help = el('details', { class: 'help' },
      el('summary', {}, 'Shortcuts'),
      el('dl', {}, ...SHORTCUTS.flatMap(([k, v]) => [el('dt', {}, k), el('dd', {}, v)])));
    const toggle = el('button', { type: 'button', class: 'side-toggle', 'aria-label': 'Show or hide the panel', onclick: () => root.classList.toggle('side-hidden') }, '☰');
    root.append(viewElement, side, toggle);
    // On a small screen the panel floats over the view: start with the picture.
    if (window.matchMedia('(max-width: 900px)').matches) root.classList.add('side-hidden');
    viewElement.append(this.status, this.notice, help);
    window.__vicinity = this.stats;

    this.view = new View(viewElement, () => this.sendHello());
    this.hud = new Hud(viewElement);
    this.timeline = new Timeline(viewElement, { changed: () => (this.dirty.step = true) });
    this.controls = new Controls(side, {
      crop: () => {
        this.dirty.crop = true;
        this.bakes.update();
      },
      edges: () => {
        // Shown or hidden at once, client side; the server is told too, so it stops (or starts)
        // computing overlays, and an overlay it sends after turning on replaces the cached one.
        this.view.setOverlayVisible(this.controls.edges.enabled);
        this.dirty.edges = true;
      },
      shading: () => {
        this.dirty.shading = true;
        this.updateLegend();
        this.updateStepNote();
      },
      quality: () => (this.dirty.quality = true),
      action: (name) => this.act(name),
      upAxis: (axis) => this.chooseUpAxis(axis),
    });
    const up = savedUpAxis(window.localStorage);
    if (up) this.controls.setUpAxis(up);
    this.bakes = new BakesPanel(rest, {
      sceneId: () => (this.series ? this.stepSceneId : this.welcome?.sceneId) || null,
      crop: () => ({ json: cropToJson(this.controls.cropState()), canonical: describeCrop(this.controls.cropState()) }),
      use: (bakeId) => {
        this.aoOnTextures = bakeId;
        this.send({ kind: 'useTextures', bakeId });
      },
    });
    this.scenes = new ScenesPanel(rest, (sceneId) => this.send({ kind: 'selectScene', sceneId }));
    this.controls.addPanel('Bakes', this.bakes.element);
    this.controls.addPanel('Scenes', this.scenes.element, true);

    this.presenter = new FramePresenter(this.view, this.hud, this.stats, () => this.controls.edges.enabled, (frame) =>
      this.timeline.frameDrawn(frame.step));
    this.decoder = new FrameDecoder({
      frame: (d) => this.presenter.frameDecoded(d),
      overlay: (d) => this.presenter.overlayDecoded(d),
      error: (message) => this.say(`decode: ${message}`, true),
    });
    this.connection = new Connection(wsUrl.href, {
      state: (s) => this.connectionState(s),
      message: (bytes) => this.receive(bytes),
    });
    this.rafId = requestAnimationFrame((t) => this.tick(t));
  }

  dispose(): void {
    cancelAnimationFrame(this.rafId);
    this.connection.dispose();
    this.decoder.dispose();
    this.input?.dispose();
    this.controls.dispose();
    this.bakes.dispose();
    this.scenes.dispose();
    this.timeline.dispose();
    this.hud.dispose();
    this.view.dispose();
    this.presenter.dispose();
    if (this.noticeTimer) clearTimeout(this.noticeTimer);
  }

  // ---- connection and messages ----

  private connectionState(s: ConnectionState): void {
    if (s.kind === 'open') {
      this.needState = true;
      this.sendHello();
      return; // 'live' once the Welcome arrives
    }
    this.welcome = null;
    this.stats.status = s.kind === 'gone' ? 'gone' : 'connecting';
    this.status.dataset.state = this.stats.status;
    this.status.textContent = s.kind === 'gone' ? `server gone · retrying in ${(s.retryMs / 1000).toFixed(1)} s` : 'connecting…';
  }

  private send(m: Outgoing): void {
    this.connection.send(encodeClient(m));
  }

  private sendHello(): void {
    if (!this.connection.isOpen) return;
    let [width, height] = this.view.viewportSize();
    const limits = this.welcome?.limits;
    if (limits?.maxViewportWidth) width = Math.min(width, limits.maxViewportWidth);
    if (limits?.maxViewportHeight) height = Math.min(height, limits.maxViewportHeight);
    this.send({ kind: 'hello', width, height, codec: this.draftCodec });
  }

  private receive(bytes: Uint8Array): void {
    let message: ServerMessage;
    try {
      message = decodeServer(bytes);
    } catch (error) {
      this.say(`unreadable server message: ${String(error)}`, true);
      return;
    }
    const k = message.kind;
    switch (k.case) {
      case 'welcome':
        return this.welcomed(k.value);
      case 'frame':
        this.stats.framesReceived++;
        this.frameAo(k.value.liveAo);
        this.presenter.received(k.value.frameId, bytes.byteLength);
        return this.decoder.pushFrame(k.value);
      case 'edgeOverlay':
        this.stats.overlaysReceived++;
        this.presenter.received(k.value.frameId, bytes.byteLength);
        if (k.value.width === 0 || k.value.height === 0) return this.view.clearOverlay(); // edges off
        return this.decoder.pushOverlay(k.value);
      case 'status':
        // "ao unavailable: ..." quotes two crops at 17 digits: readable at 4.
        return this.say(shortCrop(k.value.text), false);
      case 'error': {
        const e = k.value;
        // A step that did not load: the session stays on the step it showed, and so does the timeline.
        if (e.field === 'select_step.index') this.timeline.failed();
        return this.say(`server: ${e.message}${e.field ? ` (${e.field})` : ''}`, true);
      }
      case 'stepShown':
        return this.stepShown(stepShownOf(k.value));
      case 'seriesSteps':
        return this.seriesSteps(seriesStepsOf(k.value));
      case 'bakeProgress':
        return this.bakes.progress(k.value);
      case 'textures':
        return this.texturesChanged(k.value);
      case 'snapshotFile': {
        const file = k.value;
        this.stats.snapshots.push({ filename: file.filename, bytes: file.data.byteLength });
        // A copy: the message may view a shared buffer, which a Blob does not take.
        return download(new Blob([file.data.slice()], { type: file.mediaType }), file.filename);
      }
      default:
        return; // Pong and kinds newer than this client
    }
  }

  private welcomed(w: Welcome): void {
    this.welcome = w;
    const bounds: Bounds = { min: fromVec(w.bounds?.min), max: fromVec(w.bounds?.max) };
    const series = seriesOf(w.series);
    // A scene is the same one across reconnects when the server says so (scene_id; a series by
    // its id, whatever step the new session starts on) or, for a server that does not name
    // scenes, when its source and size are the same.
    const key = (series && `series|${series.seriesId}`) || w.sceneId || `${w.sceneSource}|${w.count}|${bounds.min}|${bounds.max}`;
    const dc = w.defaultCamera;
    const defaultCamera: CameraState = {
      eye: fromVec(dc?.eye),
      target: fromVec(dc?.target),
      up: fromVec(dc?.up),
      fovDeg: dc?.fovDeg || 40,
      orthographic: dc?.orthographic ?? false,
      orthoHeight: dc?.orthoHeight || 1,
    };
    this.defaultCamera = defaultCamera;
    if (key !== this.sceneKey || !this.camera) {
      this.sceneKey = key;
      this.bounds = bounds;
      this.camera = new OrbitCamera(this.withChosenUp(defaultCamera));
      this.camera.setSceneBounds(bounds);
      this.input?.dispose();
      this.input = new CameraInput(this.view.overlayCanvas.parentElement!, this.camera, {
        change: () => (this.dirty.camera = true),
        action: (name) => this.act(name),
        series: () => this.timeline.active,
      });
      // The session starts with the crop the scene's own textures were baked for (the server's
      // --crop-box); sending it back makes the session's crop one the client knows exactly.
      const crop = (w.textures?.available && parseCrop(w.textures.crop)) || ALL;
      this.controls.setScene(bounds, w.attributes.map((a) => ({ name: a.name, min: a.min, max: a.max })), crop, series !== null);
      this.view.clearOverlay();
      this.needState = true;
      this.scenes.setCurrent(w.sceneId);
      this.series = series;
      this.timeline.setSeries(series);
      this.stepSceneId = series ? `${series.seriesId}@${series.step}` : '';
    } else if (series && this.series) {
      // The same series again (a reconnect): its list may have grown meanwhile.
      this.series.steps = series.steps;
      this.timeline.stepsChanged(series.steps);
    }
    if (this.needState) {
      this.needState = false;
      this.dirty = { camera: true, crop: true, edges: true, shading: true, quality: true, step: false };
    }
    // A new session of the same series starts on its own step: ask again for the one on screen.
    if (series && this.timeline.resync(series.step)) this.dirty.step = true;
    this.stepHasTextures = w.textures?.available ?? false;
    this.updateStepNote();
    this.stats.sceneId = w.sceneId;
    this.stats.bounds = this.bounds;
    this.texturesChanged(w.textures);
    this.bakes.setLiveDefaults(w.liveAo);
    this.updateLegend();
    this.stats.status = 'live';
    this.status.dataset.state = 'live';
    this.status.textContent = 'live';
    // A radius that makes the median sphere overlap many others renders as one blob: say why.
    this.stats.radiusWarning = w.radiusWarning;
    if (w.radiusWarning) this.say(`scene: ${w.radiusWarning}`, true);
  }

  /** The server's default view, with the user's up axis if they chose one (on any visit). */
  private withChosenUp(camera: CameraState): CameraState {
    const up = savedUpAxis(window.localStorage);
    return up ? withUp(camera, up) : camera;
  }

  /** A new up axis: kept for the next visit, and the view stands up at once. */
  private chooseUpAxis(axis: UpAxis): void {
    saveUpAxis(window.localStorage, axis);
    if (!this.camera) return;
    this.camera.set(withUp(this.camera.get(), axis));
    this.dirty.camera = true;
  }

  private frameAo(live: LiveAo | undefined): void {
    const t = this.stats.textures;
    const applies = t !== null && t.crop === describeCrop(this.controls.cropState());
    const ao = aoOfFrame(live, this.controls.shading.ao, applies ? t.bakeId : null);
    this.stats.ao = ao;
    this.hud.setAo(ao);
    this.bakes.setLive(ao);
  }

  private texturesChanged(t: { available: boolean; crop: string; bakeId: string } | undefined): void {
    const textures = t?.available ? { available: true, crop: t.crop, bakeId: t.bakeId } : null;
    this.stats.textures = textures;
    this.bakes.setTextures(textures);
    if (textures && this.aoOnTextures !== null && textures.bakeId === this.aoOnTextures) {
      this.aoOnTextures = null;
      this.controls.setAo(true);
      this.dirty.shading = true;
    }
  }

  // ---- a series of timesteps ----

  /** The session shows another step: its ranges, bounds and textures; the camera and crop stay. */
  private stepShown(s: StepShownInfo): void {
    if (!this.series) return;
    recordStepShown(this.stats, s.step.index);
    this.timeline.stepShown(s.step, s.loadMs, s.prefetched);
    this.stepSceneId = s.sceneId || `${this.series.seriesId}@${s.step.index}`;
    if (s.bounds) {
      // Fit frames the step's spheres; the crop sliders keep the Welcome's bounds.
      this.bounds = s.bounds;
      this.camera?.setSceneBounds(s.bounds);
      this.stats.bounds = s.bounds;
    }
    // Per step, the server colours by this step's range: the legend shows that range.
    this.controls.setStepRanges(s.attributes);
    this.updateLegend();
    this.texturesChanged(s.textures);
    this.stepHasTextures = s.textures.available;
    this.updateStepNote();
  }

  private seriesSteps(m: SeriesStepsInfo): void {
    if (!this.series || (m.seriesId && m.seriesId !== this.series.seriesId)) return;
    this.series.steps = m.steps;
    this.timeline.stepsChanged(m.steps);
    if (m.message) this.say(`series: ${m.message}`, false);
  }

  /** Baked AO is per step: say when the step shown has none and the live bake does not stand in. */
  private updateStepNote(): void {
    const missing = this.series !== null && this.controls.shading.ao && !this.stepHasTextures && !this.welcome?.liveAo?.enabled;
    this.timeline.setNote(missing ? `no baked AO for step ${this.timeline.confirmed}` : '');
  }

  // ---- the per-animation-frame send ----

  private tick(now: number): void {
    this.rafId = requestAnimationFrame((t) => this.tick(t));
    this.hud.update(now, this.connection.bytesReceived);
    if (!this.welcome || !this.connection.isOpen || !this.camera) return;
    // Play's next step, when its interval passed and the last step's frame is on screen.
    this.timeline.tick(now);
    this.stats.series = this.timeline.stats();
    const d = this.dirty;
    this.dirty = { ...CLEAN };
    if (d.crop) {
      this.sentCrop = this.controls.cropState();
      this.send({ kind: 'crop', crop: this.sentCrop });
    }
    if (d.edges) this.send({ kind: 'edges', edges: this.controls.edgeSettings() });
    if (d.shading) this.send({ kind: 'shading', shading: this.controls.shadingSettings() });
    if (d.quality) this.send({ kind: 'quality', still: this.controls.view.still });
    if (d.step && this.series) {
      this.stats.selectStepsSent++;
      this.send({ kind: 'selectStep', index: this.timeline.requested });
    }
    // The camera goes last, so settings and view changed in the same animation frame are
    // rendered together (the server coalesces requests that arrive before a render starts).
    if (d.camera) {
      this.seq++;
      this.presenter.cameraSent(this.seq);
      this.stats.camera = this.camera.get();
      this.send({ kind: 'camera', seq: this.seq, camera: this.stats.camera });
    }
  }

  // ---- actions ----

  private act(name: ShortcutAction): void {
    switch (name) {
      case 'stepBack':
      case 'stepForward':
      case 'play':
      case 'firstStep':
      case 'lastStep':
        return this.timeline.act(name);
      case 'reset':
        if (this.camera && this.defaultCamera) this.camera.set(this.withChosenUp(this.defaultCamera));
        this.dirty.camera = true;
        return;
      case 'viewX':
      case 'viewY':
      case 'viewZ':
        if (!this.camera) return;
        this.camera.set(axisView(this.camera.get(), name === 'viewX' ? 'x' : name === 'viewY' ? 'y' : 'z', this.controls.view.upAxis));
        this.dirty.camera = true;
        return;
      case 'fit': {
        if (!this.camera) return;
        const [w, h] = this.view.viewportSize();
        this.camera.fit(this.sentCrop.box ?? this.bounds, w / h);
        this.dirty.camera = true;
        return;
      }
      case 'edges':
        return this.controls.toggleEdges();
      case 'thresholdDown':
        return this.controls.scaleThreshold(1 / 1.25);
      case 'thresholdUp':
        return this.controls.scaleThreshold(1.25);
      case 'hud':
        return this.hud.toggle();
      case 'snapshotExr':
        // Rendered by the server at full resolution with linear colour and depth; the file
        // arrives as a SnapshotFile after the frame.
        return this.send({ kind: 'snapshot' });
      case 'snapshot':
        void snapshotPng(this.view).then(
          (blob) => download(blob, `vicinity-${this.welcome?.sceneId || 'view'}-${new Date().toISOString().replace(/[:.]/g, '-')}.png`),
          (error) => this.say(String(error), true),
        );
    }
  }

  private updateLegend(): void {
    const s = this.controls.shadingSettings();
    if (!s.attribute) return this.view.legend.show(null);
    const range = s.range ?? this.controls.legendRange();
    const summary = this.welcome?.attributes.find((a) => a.name === s.attribute);
    const categories = summary && summary.labels.length > 0 ? { labels: summary.labels, colors: summary.labelColors } : undefined;
    this.view.legend.show({ attribute: s.attribute, colormap: s.colormap || 'viridis', lo: range.lo, hi: range.hi, log: s.log, categories });
  }

  /** A line over the view for a few seconds (server status, errors). */
  private say(text: string, isError: boolean): void {
    if (isError) this.stats.errors.push(text);
    this.notice.textContent = text;
    this.notice.hidden = false;
    this.notice.classList.toggle('error', isError);
    if (this.noticeTimer) clearTimeout(this.noticeTimer);
    this.noticeTimer = setTimeout(() => (this.notice.hidden = true), 6000);
  }
}
