// Writes a session as an MCAP recording as it goes (chunked, zstd-compressed): the Core's whole input
// (start, rx bytes, ticks, other calls) for an exact replay, and beside it what Foxglove shows (tx bytes,
// snapshots, poses, the log, settings, both maps as grids). The finished bytes are handed out in
// pieces (`take`), so nothing holds the whole file. It runs in the recording worker
// (recording/writer-host.ts), fed the core worker's journal batches, never on the Core's thread.
import { McapWriter, type IWritable, type McapTypes } from '@mcap/core';

type Message = McapTypes.Message;
import type { CoreSnapshot } from '../core/types';
import { CHANNELS, compressedImage, PROFILE, SCHEMAS, TOPIC, gridMessage, logMessage, parseMapsBlob, poseInFrame, parseMapsSections, tickPayload, type SchemaName, type StartRecord } from './format';
import { zstdCompress, zstdReady } from './zstd';

/** Uncompressed bytes per chunk: a chunk is compressed and leaves memory when it is full. */
const CHUNK_BYTES = 256 * 1024;

/** Collects what the writer produced since the last `take`. */
class PieceSink implements IWritable {
  private pieces: Uint8Array[] = [];
  private size = 0n;
  pending = 0;
  async write(buffer: Uint8Array): Promise<void> {
    this.pieces.push(buffer.slice());
    this.pending += buffer.length;
    this.size += BigInt(buffer.length);
  }
  position(): bigint {
    return this.size;
  }
  take(): Uint8Array {
    const out = new Uint8Array(this.pending);
    let at = 0;
    for (const p of this.pieces) {
      out.set(p, at);
      at += p.length;
    }
    this.pieces = [];
    this.pending = 0;
    return out;
  }
}

export class SessionRecorder {
  private readonly ids = new Map<string, number>();
  /** Messages waiting for the writer, drained in order by one loop (`drain`): a promise per message
   * on the Core's path would cost more than the message. */
  private queue: Message[] = [];
  private draining: Promise<void> | null = null;
  private seq = 0;
  private failed: string | null = null;
  private ended = false;
  /** Bytes of the file so far (handed out or not). */
  get bytesWritten(): number {
    return Number(this.sink.position());
  }

  private constructor(
    private readonly writer: McapWriter,
    private readonly sink: PieceSink,
    /** performance.now() → the recording's ns (the page's wall clock at the time origin). */
    private readonly originNs: bigint,
  ) {}

  /** Why a write failed (the writer is then unusable), or null. */
  get error(): string | null {
    return this.failed;
  }

  /** `originMs`: the epoch ms of the clock's 0 (performance.timeOrigin), so Foxglove shows the real date. */
  static async create(start: StartRecord, nowMs: number, originMs: number): Promise<SessionRecorder> {
    await zstdReady();
    const sink = new PieceSink();
    const writer = new McapWriter({
      writable: sink,
      chunkSize: CHUNK_BYTES,
      compressChunk: (data) => ({ compression: 'zstd', compressedData: zstdCompress(data) }),
    });
    const r = new SessionRecorder(writer, sink, BigInt(Math.round(originMs)) * 1_000_000n);
    await writer.start({ profile: PROFILE, library: 'emss-web (@mcap/core)' });
    const schemaIds = new Map<SchemaName, number>();
    for (const [name, text] of Object.entries(SCHEMAS) as [SchemaName, string][]) {
      schemaIds.set(name, await writer.registerSchema({ name, encoding: 'jsonschema', data: new TextEncoder().encode(text) }));
    }
    for (const c of CHANNELS) {
      const id = await writer.registerChannel({ topic: c.topic, messageEncoding: c.encoding, schemaId: c.schema ? schemaIds.get(c.schema)! : 0, metadata: new Map() });
      r.ids.set(c.topic, id);
    }
    r.json(TOPIC.start, nowMs, start);
    return r;
  }

  /** The recording's time of a `performance.now()` reading, ns. */
  ns(nowMs: number): bigint {
    return this.originNs + BigInt(Math.round(nowMs * 1e6));
  }

  private put(topic: string, nowMs: number, data: Uint8Array): void {
    if (this.ended || this.failed) return;
    const t = this.ns(nowMs);
    const channelId = this.ids.get(topic)!;
    const sequence = (this.seq = (this.seq + 1) >>> 0);
    this.queue.push({ channelId, sequence, logTime: t, publishTime: t, data });
    this.draining ??= Promise.resolve().then(() => this.drain());
  }

  private async drain(): Promise<void> {
    try {
      while (this.queue.length) {
        const batch = this.queue;
        this.queue = [];
        // The writer finalises a full chunk across an await: one message at a time, in order.
        for (const m of batch) await this.writer.addMessage(m);
      }
    } catch (e) {
      this.failed ??= String((e as Error).message ?? e);
      this.queue = [];
    } finally {
      this.draining = null;
    }
  }

  /** Until every message put so far is in the writer. */
  private async settled(): Promise<void> {
    while (this.draining) await this.draining;
  }

  private json(topic: string, nowMs: number, v: unknown): void {
    this.put(topic, nowMs, new TextEncoder().encode(JSON.stringify(v)));
  }

  rx(nowMs: number, bytes: Uint8Array): void {
    this.put(TOPIC.rx, nowMs, bytes.slice());
  }
  tx(nowMs: number, bytes: Uint8Array): void {
    if (bytes.length) this.put(TOPIC.tx, nowMs, bytes.slice());
  }
  tick(tickNowMs: number, wallMs: number | null): void {
    this.put(TOPIC.tick, tickNowMs, tickPayload(tickNowMs, wallMs));
  }
  input(nowMs: number, op: string, args: unknown[]): void {
    this.json(TOPIC.input, nowMs, { op, args });
  }

  /** A snapshot the loop took: its log entries all go in; the snapshot itself and the pose when `due`
   * (the journal marks one every 250 ms), with `task` the running one. */
  snapshot(nowMs: number, s: CoreSnapshot, due: boolean, task: unknown): void {
    for (const e of s.log) this.json(TOPIC.log, nowMs, logMessage(this.ns(nowMs), e));
    if (!due) return;
    const { log: _log, ...rest } = s;
    this.json(TOPIC.snapshot, nowMs, { ...rest, task });
    this.json(TOPIC.pose, nowMs, poseInFrame(this.ns(nowMs), s.pose));
  }

  /** The robot map every 30 s (its blob section, `exploration_section`): the heat map only at the end. */
  explorationMap(nowMs: number, section: Uint8Array): void {
    for (const m of parseMapsSections(section) ?? []) {
      const g = gridMessage(this.ns(nowMs), m);
      if (g) this.json(TOPIC.mapExploration, nowMs, g);
    }
  }

  /** Both maps at the end, as grids and as the exact blob. */
  finalMaps(nowMs: number, blob: Uint8Array): void {
    for (const m of parseMapsBlob(blob) ?? []) {
      const g = gridMessage(this.ns(nowMs), m);
      if (g) this.json(m.tag === 'HEAT' ? TOPIC.mapHeat : TOPIC.mapExploration, nowMs, g);
    }
    this.put(TOPIC.mapsBlob, nowMs, blob.slice());
  }

  /** A still of the page's camera (JPEG), at `CAMERA_EVERY_MS`. */
  cameraImage(nowMs: number, jpeg: Uint8Array): void {
    if (jpeg.length) this.json(TOPIC.camera, nowMs, compressedImage(this.ns(nowMs), jpeg));
  }

  settings(nowMs: number, settings: unknown): void {
    this.json(TOPIC.settings, nowMs, settings);
  }

  /** What the file gained since the last call (wait for the writes queued so far first). */
  async take(): Promise<Uint8Array> {
    await this.settled();
    return this.sink.take();
  }

  /** Bytes waiting to be taken. */
  get pendingBytes(): number {
    return this.sink.pending;
  }

  /** Ends the file (summary, footer); returns its last bytes. Throws if any write failed. */
  async finish(): Promise<Uint8Array> {
    await this.settled();
    if (this.failed) throw new Error(`the recording could not be written: ${this.failed}`);
    this.ended = true;
    await this.writer.end();
    return this.sink.take();
  }
}
