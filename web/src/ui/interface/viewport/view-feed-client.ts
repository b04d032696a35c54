// A view's end of the view feed (runtime/view-feed.ts): pulls one frame from the core worker per frame
// the view itself displays and keeps what it draws — the snapshot, its own copies of the heat and robot
// maps, its own trail. The Present view and every popped-out viewport have one each, so none of them
// depends on the Interface window's animation frame.
import type { CoreSnapshot, Pose } from '../../../core/types';
import type { LinkState } from '../../../runtime/messages';
import { FEED_SILENT_MS, PULL_RETRY_MS, isViewFrame, type ChannelLike, type FromFeed, type ToFeed, type ViewScene, type ViewTask } from '../../../runtime/view-feed';
import { HeatStore } from './heat-store';

const TRAIL_STEP_MM = 20;
const TRAIL_MAX_POINTS = 20_000;

/** Adds `p` to the trail when it moved at least 20 mm from the last point; keeps the last 20 000. */
export function extendTrail(trail: [number, number][], p: Pose): void {
  const last = trail[trail.length - 1];
  if (last && Math.hypot(p.x_mm - last[0], p.y_mm - last[1]) < TRAIL_STEP_MM) return;
  trail.push([p.x_mm, p.y_mm]);
  if (trail.length > TRAIL_MAX_POINTS) trail.splice(0, trail.length - TRAIL_MAX_POINTS);
}

export class ViewFeedClient {
  readonly heat: HeatStore;
  readonly exploration: HeatStore;
  readonly trail: [number, number][] = [];
  snapshot: CoreSnapshot | null = null;
  link: LinkState = 'idle';
  task: ViewTask | null = null;
  session_ms: number | null = null;
  scene: ViewScene | null = null;
  /** The core worker followed, once one answered. */
  feedId: string | null = null;
  /** Frames received from the feed (the e2e test and the benchmark count them). */
  framesReceived = 0;
  /** Called when the feed's scene (its map) changed. */
  onScene: ((scene: ViewScene) => void) | null = null;
  private lastFrameMs = -Infinity;
  private pulledAtMs = 0;
  private waiting = false;

  constructor(
    private readonly channel: ChannelLike,
    makeCanvas: (w: number, h: number) => HTMLCanvasElement | OffscreenCanvas,
    private readonly now: () => number,
    readonly viewId: string = randomId(),
  ) {
    this.heat = new HeatStore(makeCanvas);
    this.exploration = new HeatStore(makeCanvas);
    channel.onmessage = (ev) => this.receive(ev.data);
  }

  /** Stops listening (the view's window went away). */
  close(): void {
    this.channel.onmessage = null;
    this.channel.close?.();
  }

  /** A core worker answered within FEED_SILENT_MS. */
  get live(): boolean {
    return this.feedId !== null && this.now() - this.lastFrameMs < FEED_SILENT_MS;
  }

  /** The robot map's known area, m² (known cells × the cell's area); null before the first tiles. */
  get mappedM2(): number | null {
    const s = this.snapshot;
    if (!s || !(this.exploration.cell_mm > 0)) return null;
    return (s.exploration_known_cells * this.exploration.cell_mm * this.exploration.cell_mm) / 1e6;
  }

  /** Once per displayed frame of the view: asks for the next frame unless one is on its way. */
  pull(): void {
    const now = this.now();
    if (this.waiting && now - this.pulledAtMs < PULL_RETRY_MS) return;
    this.waiting = true;
    this.pulledAtMs = now;
    const m: ToFeed = {
      type: 'view-pull' as const,
      view_id: this.viewId,
      heat_version: this.heat.version,
      exploration_version: this.exploration.version,
      scene_version: this.scene?.version ?? -1,
    };
    this.channel.postMessage(m);
  }

  /** The emergency stop from this view's window (Space or Escape): every core worker listening gets it,
   * not only the one followed — a stop must not wait for the view to have chosen a feed. */
  estop(): void {
    const m: ToFeed = { type: 'view-estop', view_id: this.viewId };
    this.channel.postMessage(m);
  }

  /** Handles one message of the channel; frames for other views and other feeds are ignored. */
  receive(data: unknown): void {
    if (!isViewFrame(data) || data.view_id !== this.viewId) return;
    const now = this.now();
    if (this.feedId !== data.feed_id) {
      // Another Interface (or a replaced core worker) answers: followed only once ours fell silent,
      // and from scratch — its map versions have nothing to do with the ones held.
      if (this.feedId !== null && now - this.lastFrameMs < FEED_SILENT_MS) return;
      const fresh = this.feedId === null && this.heat.version === 0 && this.exploration.version === 0 && !this.scene;
      this.reset();
      this.feedId = data.feed_id;
      if (!fresh) {
        this.waiting = false;
        return;
      }
    }
    this.waiting = false;
    this.lastFrameMs = now;
    this.framesReceived += 1;
    this.apply(data);
  }

  private apply(m: FromFeed): void {
    this.link = m.link;
    this.task = m.task;
    this.session_ms = m.session_ms;
    if (m.scene) {
      this.scene = m.scene;
      this.onScene?.(m.scene);
    }
    const s = m.snapshot;
    // A new Core (a new connect) starts its map versions again: what is held belongs to the old one.
    if (s && (s.heat_version < this.heat.version || s.exploration_version < this.exploration.version)) {
      this.heat.clear();
      this.exploration.clear();
      this.trail.length = 0;
      this.snapshot = s;
      return; // the next pull asks for everything
    }
    if (m.heat) this.heat.apply(m.heat);
    if (m.exploration) this.exploration.apply(m.exploration);
    this.snapshot = s;
    if (s) extendTrail(this.trail, s.pose);
    else if (m.link === 'idle') this.trail.length = 0;
  }

  private reset(): void {
    this.heat.clear();
    this.exploration.clear();
    this.trail.length = 0;
    this.snapshot = null;
    this.scene = null;
    this.task = null;
    this.session_ms = null;
  }
}

function randomId(): string {
  return typeof crypto !== 'undefined' && 'randomUUID' in crypto ? crypto.randomUUID() : `view-${Math.random().toString(36).slice(2)}`;
}
