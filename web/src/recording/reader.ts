// Reads a recording back: the Core's input in file order (the order it happened) for a replay, and
// the channel list for the reference checks. A file that is not an emss recording is a clear error.
import { McapStreamReader, type TypedMcapRecord } from '@mcap/core';
import { FORMAT_VERSION, TOPIC, parseTick, type InputRecord, type StartRecord } from './format';
import { zstdDecompress, zstdReady } from './zstd';

export type ReplayEvent =
  | { kind: 'rx'; atMs: number; bytes: Uint8Array }
  | { kind: 'tick'; atMs: number; nowMs: number; wallMs: number | null }
  | { kind: 'input'; atMs: number; input: InputRecord }
  | { kind: 'tx'; atMs: number; bytes: Uint8Array };

export interface Recording {
  start: StartRecord;
  /** In file order; `atMs` is ms from the first message. */
  events: ReplayEvent[];
  durationMs: number;
  /** The recorded Core's maps at the end (`/maps/blob`), if the file has them. */
  finalMaps: Uint8Array | null;
  channels: { topic: string; encoding: string; schema: string }[];
  /** False for a file that ends early (a recorder that failed, a page closed mid-recording): it holds
   * its records up to the last whole one, and replays up to there. */
  complete: boolean;
}

export class RecordingError extends Error {
  constructor(message: string) {
    super(message);
    this.name = 'RecordingError';
  }
}

/** Every record of an MCAP file, chunks decompressed (zstd or none). */
export async function mcapRecords(bytes: Uint8Array): Promise<TypedMcapRecord[]> {
  const { records, unread } = await readRecords(bytes);
  if (unread) throw new RecordingError(endsEarly(unread));
  return records;
}

function endsEarly(unread: number): string {
  return `the MCAP file ends early (${unread} bytes unread): was the recording stopped properly?`;
}

/** The whole records of an MCAP file, and the bytes after the last one (0 for a complete file). */
async function readRecords(bytes: Uint8Array): Promise<{ records: TypedMcapRecord[]; unread: number }> {
  await zstdReady();
  const reader = new McapStreamReader({ decompressHandlers: { zstd: (buf, size) => zstdDecompress(buf, size) } });
  reader.append(bytes);
  const out: TypedMcapRecord[] = [];
  try {
    // A long file is read in slices of ~30 ms so a worker reading it keeps answering (its heartbeat).
    let sliceEnd = performance.now() + 30;
    for (let r = reader.nextRecord(); r; r = reader.nextRecord()) {
      out.push(r);
      if (performance.now() > sliceEnd) {
        await new Promise((done) => setTimeout(done, 0));
        sliceEnd = performance.now() + 30;
      }
    }
  } catch (e) {
    throw new RecordingError(`not a readable MCAP file: ${(e as Error).message ?? e}`);
  }
  return { records: out, unread: reader.done() ? 0 : Math.max(1, reader.bytesRemaining()) };
}

export async function readRecording(bytes: Uint8Array): Promise<Recording> {
  const { records, unread } = await readRecords(bytes);
  const topics = new Map<number, string>();
  const schemas = new Map<number, string>();
  const channels: Recording['channels'] = [];
  let start: StartRecord | null = null;
  let t0: bigint | null = null;
  let last = 0n;
  let finalMaps: Uint8Array | null = null;
  const events: ReplayEvent[] = [];
  const decoder = new TextDecoder();
  for (const r of records) {
    if (r.type === 'Schema') schemas.set(r.id, r.name);
    else if (r.type === 'Channel') {
      if (!topics.has(r.id)) channels.push({ topic: r.topic, encoding: r.messageEncoding, schema: schemas.get(r.schemaId) ?? '' });
      topics.set(r.id, r.topic);
    } else if (r.type === 'Message') {
      const topic = topics.get(r.channelId);
      t0 ??= r.logTime;
      if (r.logTime > last) last = r.logTime;
      const atMs = Number(r.logTime - t0) / 1e6;
      if (topic === TOPIC.start) {
        start = JSON.parse(decoder.decode(r.data)) as StartRecord;
        if (start.format !== FORMAT_VERSION) throw new RecordingError(`recording format ${String(start.format)}; this app replays format ${FORMAT_VERSION}`);
      } else if (topic === TOPIC.rx) events.push({ kind: 'rx', atMs, bytes: r.data });
      else if (topic === TOPIC.tx) events.push({ kind: 'tx', atMs, bytes: r.data });
      else if (topic === TOPIC.tick) {
        const t = parseTick(r.data);
        if (!t) throw new RecordingError(`a ${TOPIC.tick} message is ${r.data.length} bytes; a tick is 16`);
        events.push({ kind: 'tick', atMs, ...t });
      } else if (topic === TOPIC.input) events.push({ kind: 'input', atMs, input: JSON.parse(decoder.decode(r.data)) as InputRecord });
      else if (topic === TOPIC.mapsBlob) finalMaps = r.data;
    }
  }
  // A file cut short still replays when it got as far as its start (the first chunk).
  if (!start && unread) throw new RecordingError(endsEarly(unread));
  if (!start) throw new RecordingError(`the file has no ${TOPIC.start} message: it is an MCAP file, but not an emss recording`);
  return { start, events, durationMs: t0 === null ? 0 : Number(last - t0) / 1e6, finalMaps, channels, complete: unread === 0 };
}
