// The journal on the Core's path: every call into the Core and every byte out is appended, as it
// happens, to a preallocated batch (one ArrayBuffer: event times, kinds, byte ranges and a pool for the
// serial bytes), and a full batch is handed to the recording worker by transferring that buffer — no
// copy, no encoding, no allocation on the Core's thread. Everything else (JSON, MCAP records, zstd)
// happens in the recording worker (recording/writer-host.ts), which reads the batch back in order
// (`readBatch`) and returns the buffer for the next one.

/** Events per batch: at a frame every 15 ms (a few rx chunks, a tick, sometimes tx) a batch holds
 * ~15 s, so the timer's hand-over (recording-control.ts, every 10 s) is what usually sends it. Each
 * hand-over costs the Core's thread a message (~40 µs) and an answer: fewer, larger batches. */
export const BATCH_EVENTS = 4096;
/** The serial bytes a batch holds (a frame's 56 bytes × ~1700 frames, with room); a fuller batch goes early. */
export const BATCH_POOL_BYTES = 256 * 1024;
/** A chunk of bytes larger than this goes as its own object (a copy), not through the pool. */
const POOL_MAX_CHUNK = 4096;

/** What an event is; the byte events use the pool, the others `objects`. */
export const KIND = {
  rx: 1,
  tx: 2,
  tick: 3,
  /** objects[at]: `{ op, args }`, a call into the Core by the wasm method name. */
  input: 4,
  /** objects[at]: `SnapshotEvent`. */
  snapshot: 5,
  /** objects[at]: the robot map's blob section (Uint8Array, transferred). */
  explorationMap: 6,
  /** objects[at]: both maps' EMSSMAPS blob at the end (Uint8Array, transferred). */
  finalMaps: 7,
  /** objects[at]: a JPEG still (Uint8Array, transferred). */
  camera: 8,
  /** objects[at]: the Core's `settings_json()` text. */
  settings: 9,
  /** A byte event too large for the pool: objects[at] is its Uint8Array; `len` the byte kind. */
  bigBytes: 10,
} as const;

/** A snapshot as the Core gave it: its JSON text (the writer parses it), and whether it is due on the
 * snapshot channel (else only its log entries go in); `tasks`: `tasks_json()` when taken with it
 * (null: the last one taken still holds). */
export interface SnapshotEvent {
  json: string;
  due: boolean;
  tasks: string | null;
}

/** A batch as it travels (the buffer transferred). */
export interface BatchMessage {
  type: 'batch';
  seq: number;
  buffer: ArrayBuffer;
  /** Events in it. */
  n: number;
  objects: unknown[];
}

const layout = (events: number) => {
  const f64 = events * 8;
  return { extra: f64, at: 2 * f64, len: 2 * f64 + events * 4, kind: 2 * f64 + events * 8, pool: 2 * f64 + events * 9, bytes: 2 * f64 + events * 9 + BATCH_POOL_BYTES };
};
const LAYOUT = layout(BATCH_EVENTS);

/** The typed views of one batch buffer. */
class Views {
  readonly time: Float64Array;
  readonly extra: Float64Array;
  readonly at: Uint32Array;
  readonly len: Uint32Array;
  readonly kind: Uint8Array;
  readonly pool: Uint8Array;
  constructor(readonly buffer: ArrayBuffer) {
    if (buffer.byteLength !== LAYOUT.bytes) throw new Error(`a journal batch is ${LAYOUT.bytes} bytes, this one ${buffer.byteLength}`);
    this.time = new Float64Array(buffer, 0, BATCH_EVENTS);
    this.extra = new Float64Array(buffer, LAYOUT.extra, BATCH_EVENTS);
    this.at = new Uint32Array(buffer, LAYOUT.at, BATCH_EVENTS);
    this.len = new Uint32Array(buffer, LAYOUT.len, BATCH_EVENTS);
    this.kind = new Uint8Array(buffer, LAYOUT.kind, BATCH_EVENTS);
    this.pool = new Uint8Array(buffer, LAYOUT.pool, BATCH_POOL_BYTES);
  }
}

/** Buffers the writer gave back, kept for the next batches (more would be garbage). */
const SPARE_BUFFERS = 4;

export class EventJournal {
  private v: Views;
  private n = 0;
  private used = 0;
  private objects: unknown[] = [];
  private transfer: ArrayBuffer[] = [];
  private seq = 0;
  private spare: ArrayBuffer[] = [];
  /** When the batch in hand got its first event (the timer hands over one older than a few seconds). */
  private firstAtMs = 0;

  constructor(private readonly handOver: (m: BatchMessage, transfer: ArrayBuffer[]) => void) {
    this.v = new Views(new ArrayBuffer(LAYOUT.bytes));
  }

  /** Events waiting in the batch in hand. */
  get pending(): number {
    return this.n;
  }

  /** When the batch in hand got its first event (meaningless when `pending` is 0). */
  get oldestMs(): number {
    return this.firstAtMs;
  }

  /** Batches handed over so far. */
  get batches(): number {
    return this.seq;
  }

  rx(nowMs: number, bytes: Uint8Array): void {
    this.bytes(KIND.rx, nowMs, bytes);
  }

  tx(nowMs: number, bytes: Uint8Array): void {
    if (bytes.length) this.bytes(KIND.tx, nowMs, bytes);
  }

  tick(nowMs: number, wallMs: number | null): void {
    const i = this.slot(nowMs);
    this.v.kind[i] = KIND.tick;
    this.v.extra[i] = wallMs ?? Number.NaN;
    this.done();
  }

  input(nowMs: number, op: string, args: unknown[]): void {
    this.object(KIND.input, nowMs, { op, args });
  }

  snapshot(nowMs: number, e: SnapshotEvent): void {
    this.object(KIND.snapshot, nowMs, e);
  }

  settings(nowMs: number, json: string): void {
    this.object(KIND.settings, nowMs, json);
  }

  /** `bytes` is handed over (transferred) when it owns its whole buffer, so the caller must not keep it. */
  explorationMap(nowMs: number, section: Uint8Array): void {
    this.object(KIND.explorationMap, nowMs, this.owned(section));
  }

  finalMaps(nowMs: number, blob: Uint8Array): void {
    this.object(KIND.finalMaps, nowMs, this.owned(blob));
  }

  camera(nowMs: number, jpeg: Uint8Array): void {
    if (jpeg.length) this.object(KIND.camera, nowMs, this.owned(jpeg));
  }

  /** Hands the batch in hand to the writer now (Stop, the timer), even when not full. */
  flush(): void {
    if (this.n === 0) return;
    const m: BatchMessage = { type: 'batch', seq: this.seq++, buffer: this.v.buffer, n: this.n, objects: this.objects };
    const transfer = [this.v.buffer, ...this.transfer];
    this.v = new Views(this.spare.pop() ?? new ArrayBuffer(LAYOUT.bytes));
    this.n = 0;
    this.used = 0;
    this.objects = [];
    this.transfer = [];
    this.handOver(m, transfer);
  }

  /** A buffer the writer has read, for a later batch. */
  recycle(buffer: ArrayBuffer): void {
    if (buffer.byteLength === LAYOUT.bytes && this.spare.length < SPARE_BUFFERS) this.spare.push(buffer);
  }

  private slot(nowMs: number): number {
    const i = this.n;
    if (i === 0) this.firstAtMs = nowMs;
    this.v.time[i] = nowMs;
    return i;
  }

  /** The event at `n` is written: count it, hand the batch over when full. */
  private done(): void {
    if (++this.n === BATCH_EVENTS) this.flush();
  }

  private bytes(kind: number, nowMs: number, b: Uint8Array): void {
    if (b.length > POOL_MAX_CHUNK) {
      this.object(KIND.bigBytes, nowMs, b.slice(), kind);
      return;
    }
    if (this.used + b.length > BATCH_POOL_BYTES) this.flush();
    const i = this.slot(nowMs);
    this.v.kind[i] = kind;
    this.v.at[i] = this.used;
    this.v.len[i] = b.length;
    this.v.pool.set(b, this.used);
    this.used += b.length;
    this.done();
  }

  private object(kind: number, nowMs: number, o: unknown, len = 0): void {
    const i = this.slot(nowMs);
    this.v.kind[i] = kind;
    this.v.at[i] = this.objects.length;
    this.v.len[i] = len;
    this.objects.push(o);
    if (o instanceof Uint8Array && o.byteOffset === 0 && o.byteLength === o.buffer.byteLength && o.buffer instanceof ArrayBuffer) this.transfer.push(o.buffer);
    this.done();
  }

  /** `b` itself when it owns its whole buffer (it will be transferred), else a copy that does. */
  private owned(b: Uint8Array): Uint8Array {
    return b.byteOffset === 0 && b.byteLength === b.buffer.byteLength && b.buffer instanceof ArrayBuffer ? b : b.slice();
  }
}

/** One event of a batch, as the writer reads it. */
export type JournalEvent =
  | { kind: 'rx' | 'tx'; nowMs: number; bytes: Uint8Array }
  | { kind: 'tick'; nowMs: number; wallMs: number | null }
  | { kind: 'input'; nowMs: number; op: string; args: unknown[] }
  | { kind: 'snapshot'; nowMs: number; snapshot: SnapshotEvent }
  | { kind: 'settings'; nowMs: number; json: string }
  | { kind: 'explorationMap' | 'finalMaps' | 'camera'; nowMs: number; bytes: Uint8Array };

/** The events of a batch in the order they happened. Byte events are views into the batch's buffer:
 * copy them before the buffer goes back. */
export function* readBatch(m: BatchMessage): Generator<JournalEvent> {
  const v = new Views(m.buffer);
  if (!(m.n >= 0 && m.n <= BATCH_EVENTS)) throw new Error(`a journal batch says it holds ${m.n} events; a batch holds 0 to ${BATCH_EVENTS}`);
  for (let i = 0; i < m.n; i++) {
    const nowMs = v.time[i]!;
    const kind = v.kind[i]!;
    const at = v.at[i]!;
    switch (kind) {
      case KIND.rx:
      case KIND.tx:
        yield { kind: kind === KIND.rx ? 'rx' : 'tx', nowMs, bytes: v.pool.subarray(at, at + v.len[i]!) };
        break;
      case KIND.bigBytes:
        yield { kind: v.len[i] === KIND.rx ? 'rx' : 'tx', nowMs, bytes: m.objects[at] as Uint8Array };
        break;
      case KIND.tick: {
        const wall = v.extra[i]!;
        yield { kind: 'tick', nowMs, wallMs: Number.isNaN(wall) ? null : wall };
        break;
      }
      case KIND.input: {
        const o = m.objects[at] as { op: string; args: unknown[] };
        yield { kind: 'input', nowMs, op: o.op, args: o.args };
        break;
      }
      case KIND.snapshot:
        yield { kind: 'snapshot', nowMs, snapshot: m.objects[at] as SnapshotEvent };
        break;
      case KIND.settings:
        yield { kind: 'settings', nowMs, json: m.objects[at] as string };
        break;
      case KIND.explorationMap:
      case KIND.finalMaps:
      case KIND.camera:
        yield { kind: kind === KIND.camera ? 'camera' : kind === KIND.finalMaps ? 'finalMaps' : 'explorationMap', nowMs, bytes: m.objects[at] as Uint8Array };
        break;
      default:
        throw new Error(`journal event ${i} of batch ${m.seq} has kind ${kind}; the kinds are 1 to ${KIND.bigBytes}`);
    }
  }
}
