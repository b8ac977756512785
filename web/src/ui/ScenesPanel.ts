// The scene picker: the server's loaded scenes and the loadable files of its data directory
// (REST), a click loads a file (POST /scenes) if need be and switches this session to the scene
// (ClientMessage.select_scene; the server answers with a new Welcome).
import { type DataFile, RestClient, RestError, type SceneInfo } from '../rest';
import { el } from './dom';

export class ScenesPanel {
  readonly element = el('div', { class: 'scenes' });
  private readonly list = el('ul');
  private readonly message = el('div', { class: 'message' });
  private current: string | null = null;
  private scenes: SceneInfo[] = [];
  private files: DataFile[] = [];

  constructor(
    private readonly rest: RestClient,
    private readonly select: (sceneId: string) => void,
  ) {
    this.element.append(
      el('button', { type: 'button', class: 'refresh', onclick: () => void this.refresh() }, 'Refresh'),
      this.message,
      this.list,
    );
    void this.refresh();
  }

  /** The session's scene (from Welcome). */
  setCurrent(sceneId: string): void {
    this.current = sceneId;
    this.render();
  }

  dispose(): void {
    this.element.remove();
  }

  async refresh(): Promise<void> {
    try {
      const [scenes, data] = await Promise.all([this.rest.scenes(), this.rest.dataFiles()]);
      this.scenes = scenes.scenes;
      this.files = data.files;
      this.message.textContent = this.files.length ? '' : 'The server has no data directory (--data) with other scenes.';
    } catch (error) {
      this.message.textContent =
        error instanceof RestError && error.status === 404 ? 'This server has no scene API (/api/v1).' : `Could not list scenes: ${String(error)}`;
    }
    this.render();
  }

  private async open(file: DataFile): Promise<void> {
    try {
      this.message.textContent = `Loading ${file.path}...`;
      const scene = file.scene ?? (await this.rest.loadScene(file.path)).id;
      this.message.textContent = '';
      this.select(scene);
      void this.refresh();
    } catch (error) {
      this.message.textContent = `Could not load ${file.path}: ${error instanceof Error ? error.message : String(error)}`;
    }
  }

  private render(): void {
    const item = (label: string, detail: string, id: string | null, action: () => void, current = id !== null && id === this.current) =>
      el('li', { class: current ? 'current' : '' },
        el('button', { type: 'button', disabled: current, onclick: action, 'data-scene': id ?? '' }, label),
        el('span', { class: 'detail' }, detail));
    // A series is one row (its steps are the timeline's), current while the session shows any of its steps.
    const series = new Set(this.scenes.filter((s) => s.series?.id === s.id).map((s) => s.id));
    const stepOfListed = (s: SceneInfo) => s.series != null && s.series.id !== s.id && series.has(s.series.id);
    const loaded = this.scenes.filter((s) => !stepOfListed(s)).map((s) => {
      const current = s.id === this.current || (s.series?.id === s.id && this.current?.startsWith(`${s.id}@`) === true);
      const detail = `${s.count.toLocaleString()} particles${s.series ? `, ${s.series.steps} steps` : ''}`;
      return item(s.id, detail, s.id, () => this.select(s.id), current);
    });
    const unloaded = this.files
      .filter((f) => f.scene === null)
      .map((f) => item(f.path, `${(f.bytes / 1e6).toFixed(1)} MB, not loaded`, null, () => void this.open(f)));
    this.list.replaceChildren(...loaded, ...unloaded);
  }
}
