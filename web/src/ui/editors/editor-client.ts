// The page's side of the editor messages: each command to the core worker is a promise that settles
// with the worker's reply (or rejects with the core's message). A reply that never comes (the worker
// was replaced after a stall) rejects after a timeout, so the editors never wait forever.
import type { EditorCommand, FromCoreEditor, ToCoreEditor } from '../../runtime/editor-messages';

export const EDITOR_REPLY_TIMEOUT_MS = 5000;

export interface EditorChannel {
  sendEditor(m: ToCoreEditor): void;
  onEditorReply: ((m: FromCoreEditor) => void) | null;
}

interface Pending {
  resolve(v: unknown): void;
  reject(e: Error): void;
  timer: ReturnType<typeof setTimeout>;
}

export class EditorClient {
  private nextId = 1;
  private readonly pending = new Map<number, Pending>();

  constructor(private readonly channel: EditorChannel, private readonly timeoutMs = EDITOR_REPLY_TIMEOUT_MS) {
    channel.onEditorReply = (m) => this.onReply(m);
  }

  request<T = unknown>(command: EditorCommand): Promise<T> {
    const id = this.nextId++;
    return new Promise<T>((resolve, reject) => {
      const timer = setTimeout(() => {
        this.pending.delete(id);
        reject(new Error(`the core did not answer "${command.cmd}" within ${this.timeoutMs / 1000} s`));
      }, this.timeoutMs);
      this.pending.set(id, { resolve: resolve as (v: unknown) => void, reject, timer });
      this.channel.sendEditor({ type: 'editor', id, command });
    });
  }

  get inFlight(): number {
    return this.pending.size;
  }

  private onReply(m: FromCoreEditor): void {
    const p = this.pending.get(m.id);
    if (!p) return;
    this.pending.delete(m.id);
    clearTimeout(p.timer);
    if (m.ok) p.resolve(m.result);
    else p.reject(new Error(m.error));
  }
}
