// The view feed: how the Present view (its own tab, `#/present`) and popped-out viewports get the robot
// from the core worker itself, not from the main window's animation frame — a hidden or minimised
// Interface draws nothing, but its core worker keeps running and keeps answering.
//
// One BroadcastChannel (`VIEW_FEED_CHANNEL`, same origin only) joins every view to every core worker of
// the browser. A view pulls once per its own displayed frame (`view-pull`, with the map versions it
// holds, so only changed tiles come back, as for the Interface's own frames); the core worker answers
// `view-frame` addressed to that view. A view follows the first feed that answers (`feed_id`) and takes
// another one only after `FEED_SILENT_MS` without a frame (two Interfaces in one browser, a core worker
// replaced after a hang). The channel structured-clones (no transfer), which a few changed 64×64 tiles
// per frame easily bear.
//
// This module is free of worker globals: `core-worker.ts` wires `ViewFeedServer` to a real channel, the
// unit tests to a fake one.
import type { CoreSnapshot, ExplorationTiles, HeatTiles, TaskInfo } from '../core/types';
import type { LinkState, ViewMap } from './messages';

export type { ViewMap };

export const VIEW_FEED_CHANNEL = 'emss-view-feed.v1';
/** A view whose feed has sent nothing for this long says so, and listens to any feed again. */
export const FEED_SILENT_MS = 2000;
/** A pull not answered within this long is sent again (the worker was replaced, a message was lost). */
export const PULL_RETRY_MS = 500;

/** What a view shows besides the Core's frames; `version` changes whenever the map does. */
export interface ViewScene {
  version: number;
  map: ViewMap | null;
}

/** The running (or last) task of the Task Manager, for the watcher. */
export interface ViewTask {
  name: string;
  state: TaskInfo['state'];
  /** 0…1, as the task reports it (exploration tasks report 0 until done). */
  progress: number;
  /** Why it was interrupted or failed. */
  reason?: string;
}

export type ToFeed =
  | {
      type: 'view-pull';
      view_id: string;
      heat_version: number;
      exploration_version: number;
      /** The scene version the view holds (-1: none yet, so any feed sends its scene). */
      scene_version: number;
    }
  /** Space or Escape in a view: every window that shows the robot can stop it (no button, only the keys). */
  | { type: 'view-estop'; view_id: string };

export type FromFeed = {
  type: 'view-frame';
  view_id: string;
  feed_id: string;
  link: LinkState;
  snapshot: CoreSnapshot | null;
  heat: HeatTiles | null;
  exploration: ExplorationTiles | null;
  task: ViewTask | null;
  /** Time since the session connected, by the worker's clock, ms; null while not connected. */
  session_ms: number | null;
  /** Only when the view's `scene_version` is not the current one. */
  scene?: ViewScene;
};

/** The part of a BroadcastChannel the feed uses (a fake in the unit tests). */
export interface ChannelLike {
  postMessage(m: unknown): void;
  onmessage: ((ev: MessageEvent) => void) | null;
  close?(): void;
}

/** What the core worker gives the feed for each pull: its loop's view of the Core, or nothing. */
export interface FeedSource {
  link(): LinkState;
  /** The Core's snapshot (log left for the Interface) and the tiles changed since the versions; null without a Core. */
  frame(heatVersion: number, explorationVersion: number): { snapshot: CoreSnapshot | null; heat: HeatTiles | null; exploration: ExplorationTiles | null; session_ms: number | null } | null;
  tasks(): TaskInfo[] | null;
  /** The emergency stop, at once (the loop's urgent command). */
  estop(): void;
}

export function isViewPull(m: unknown): m is Extract<ToFeed, { type: 'view-pull' }> {
  if (typeof m !== 'object' || m === null) return false;
  const p = m as Partial<Extract<ToFeed, { type: 'view-pull' }>>;
  return p.type === 'view-pull' && typeof p.view_id === 'string' && typeof p.heat_version === 'number' && typeof p.exploration_version === 'number' && typeof p.scene_version === 'number';
}

export function isViewFrame(m: unknown): m is FromFeed {
  return typeof m === 'object' && m !== null && (m as { type?: unknown }).type === 'view-frame' && typeof (m as { view_id?: unknown }).view_id === 'string';
}

/** The task a watcher wants to see: the running one, else the last one that ended, else the next waiting. */
export function currentTask(list: readonly TaskInfo[] | null): ViewTask | null {
  if (!list || !list.length) return null;
  const pick =
    list.find((t) => t.state === 'Running') ??
    [...list].reverse().find((t) => t.state !== 'Waiting') ??
    list.find((t) => t.state === 'Waiting')!;
  return { name: pick.name, state: pick.state, progress: pick.progress, ...('reason' in pick ? { reason: pick.reason } : {}) };
}

/** The core worker's end: answers every view's pull with that view's frame. */
export class ViewFeedServer {
  private scene: ViewScene = { version: 0, map: null };

  constructor(
    private readonly channel: ChannelLike,
    private readonly source: FeedSource,
    readonly feedId: string,
  ) {
    channel.onmessage = (ev) => {
      if (isViewPull(ev.data)) this.answer(ev.data);
      else if (typeof ev.data === 'object' && ev.data !== null && (ev.data as { type?: unknown }).type === 'view-estop') this.source.estop();
    };
  }

  /** The Interface's map changed (an emulator start, a real robot: none). */
  setMap(map: ViewMap | null): void {
    this.scene = { version: this.scene.version + 1, map };
  }

  private answer(p: Extract<ToFeed, { type: 'view-pull' }>): void {
    const f = this.source.frame(p.heat_version, p.exploration_version);
    const reply: FromFeed = {
      type: 'view-frame',
      view_id: p.view_id,
      feed_id: this.feedId,
      link: this.source.link(),
      snapshot: f?.snapshot ?? null,
      heat: f?.heat ?? null,
      exploration: f?.exploration ?? null,
      task: f?.snapshot ? currentTask(this.source.tasks()) : null,
      session_ms: f?.session_ms ?? null,
      ...(p.scene_version !== this.scene.version ? { scene: this.scene } : {}),
    };
    this.channel.postMessage(reply);
  }
}
