// The REST API of /api/v1 (the contract in proto/: scenes, data files, bake jobs). Errors are
// RFC 9457 problem documents; RestError carries their detail and field for the panels to show.

export interface SceneInfo {
  id: string;
  source: string;
  count: number;
  textures: { available: boolean; crop: string; resolution: number };
  /** A series of timesteps (its own entry, id = series id) or one of its steps (id `<series>@<k>`). */
  series?: { id: string; step: number; steps: number; follow: boolean } | null;
}

export interface DataFile {
  path: string;
  bytes: number;
  scene: string | null;
}

export type BakeState = 'queued' | 'running' | 'done' | 'failed' | 'cancelled';

export interface Bake {
  id: string;
  scene: string;
  crop: string;
  state: BakeState;
  progress: number;
  particles_done: number;
  rays: number;
  rays_per_second: number;
  eta_s: number | null;
  error: string;
  params?: Record<string, unknown>;
  /** Only in a POST response: an identical bake was already queued, running or done. */
  existing?: boolean;
}

export interface BakeParams {
  resolution: number;
  samples: number;
  hidden_probe: number;
  light: { direction: [number, number, number]; intensity: number } | null;
}

export class RestError extends Error {
  constructor(
    readonly status: number,
    message: string,
    readonly field: string | undefined,
  ) {
    super(message);
  }
}

export class RestClient {
  constructor(
    private readonly base: URL,
    private readonly token: string | null,
  ) {}

  scenes(): Promise<{ scenes: SceneInfo[] }> {
    return this.request('GET', 'scenes');
  }

  dataFiles(): Promise<{ files: DataFile[] }> {
    return this.request('GET', 'data');
  }

  loadScene(path: string): Promise<SceneInfo> {
    return this.request('POST', 'scenes', { path });
  }

  bakes(): Promise<{ bakes: Bake[] }> {
    return this.request('GET', 'bakes');
  }

  submitBake(scene: string, crop: Record<string, unknown>, params: BakeParams): Promise<Bake> {
    return this.request('POST', 'bakes', { scene, crop, params });
  }

  cancelBake(id: string): Promise<Bake> {
    return this.request('DELETE', `bakes/${encodeURIComponent(id)}`);
  }

  private async request<T>(method: string, path: string, body?: unknown): Promise<T> {
    const headers: Record<string, string> = { Accept: 'application/json' };
    if (this.token) headers.Authorization = `Bearer ${this.token}`;
    if (body !== undefined) headers['Content-Type'] = 'application/json';
    const response = await fetch(new URL(path, this.base), {
      method,
      headers,
      body: body === undefined ? null : JSON.stringify(body),
      cache: 'no-store',
    });
    const text = await response.text();
    let json: Record<string, unknown> = {};
    try {
      if (text) json = JSON.parse(text) as Record<string, unknown>;
    } catch {
      // Not JSON (a proxy's error page): the status line below says what happened.
    }
    if (!response.ok) {
      const detail = typeof json.detail === 'string' ? json.detail : `${response.status} ${response.statusText}`;
      throw new RestError(response.status, detail, typeof json.field === 'string' ? json.field : undefined);
    }
    return json as T;
  }
}
