// The journal on the Core's path (web/src/recording/batch.ts): events go into preallocated batches in
// the order they happen and come back out of a transferred batch the same, to the last bit; a full
// batch (events or serial bytes) is handed over at once; the buffers are transferred, not copied.
import { describe, expect, it } from 'vitest';
import { BATCH_EVENTS, BATCH_POOL_BYTES, EventJournal, readBatch, type BatchMessage, type JournalEvent } from '../../web/src/recording/batch';

/** A journal whose batches travel as they would between workers (structured clone with transfer). */
function journal(): { j: EventJournal; batches: BatchMessage[]; sent: ArrayBuffer[][] } {
  const batches: BatchMessage[] = [];
  const sent: ArrayBuffer[][] = [];
  const j = new EventJournal((m, transfer) => {
    sent.push(transfer);
    batches.push(structuredClone(m, { transfer }));
  });
  return { j, batches, sent };
}

const events = (bs: BatchMessage[]): JournalEvent[] => bs.flatMap((b) => [...readBatch(b)]);

describe('the recording journal', () => {
  it('gives back every event in order, with its time and bytes to the last bit', () => {
    const { j, batches } = journal();
    j.rx(1.25, Uint8Array.of(19, 5, 1));
    j.tick(15.000000000000002, 1.7e12 + 0.5);
    j.tx(15.5, Uint8Array.of(145, 0, 100, 0, 100));
    j.tx(15.6, new Uint8Array(0)); // nothing sent: not an event
    j.input(16, 'set_joystick', [0.3, -0.8]);
    j.tick(30, null);
    j.snapshot(31, { json: '{"a":1}', due: true, tasks: '[]' });
    j.settings(32, '{"k":2}');
    const section = Uint8Array.of(9, 8, 7);
    j.explorationMap(33, section);
    const big = new Uint8Array(10_000).map((_, i) => i & 255);
    j.rx(34, big);
    j.flush();
    expect(batches).toHaveLength(1);
    expect(section.byteLength).toBe(0); // handed over (transferred), not copied
    expect(events(batches)).toEqual([
      { kind: 'rx', nowMs: 1.25, bytes: Uint8Array.of(19, 5, 1) },
      { kind: 'tick', nowMs: 15.000000000000002, wallMs: 1.7e12 + 0.5 },
      { kind: 'tx', nowMs: 15.5, bytes: Uint8Array.of(145, 0, 100, 0, 100) },
      { kind: 'input', nowMs: 16, op: 'set_joystick', args: [0.3, -0.8] },
      { kind: 'tick', nowMs: 30, wallMs: null },
      { kind: 'snapshot', nowMs: 31, snapshot: { json: '{"a":1}', due: true, tasks: '[]' } },
      { kind: 'settings', nowMs: 32, json: '{"k":2}' },
      { kind: 'explorationMap', nowMs: 33, bytes: Uint8Array.of(9, 8, 7) },
      { kind: 'rx', nowMs: 34, bytes: big },
    ]);
  });

  it('hands a batch over when it is full of events or of bytes, and transfers its buffer', () => {
    const { j, batches, sent } = journal();
    for (let i = 0; i < BATCH_EVENTS; i++) j.tick(i, null);
    expect(batches).toHaveLength(1);
    expect(batches[0]!.n).toBe(BATCH_EVENTS);
    expect(j.pending).toBe(0);
    expect(sent[0]![0]!.byteLength).toBe(0); // detached on this side
    const chunk = new Uint8Array(1000).fill(7);
    const fit = Math.floor(BATCH_POOL_BYTES / chunk.length);
    for (let i = 0; i <= fit; i++) j.rx(i, chunk);
    expect(batches).toHaveLength(2);
    expect(batches[1]!.n).toBe(fit);
    j.flush();
    const rx = events(batches.slice(1));
    expect(rx).toHaveLength(fit + 1);
    expect(rx.every((e) => e.kind === 'rx' && e.bytes.length === 1000 && e.bytes.every((b) => b === 7))).toBe(true);
  });

  it('reuses a buffer the writer gave back, and a batch it cannot read is a clear error', () => {
    const { j, batches } = journal();
    j.tick(1, null);
    j.flush();
    const back = batches[0]!.buffer;
    j.recycle(back);
    j.tick(2, null);
    j.tick(3, null);
    j.flush(); // the batch in hand when the buffer came back
    j.tick(4, null);
    j.flush(); // this one is written in the recycled buffer
    expect(back.byteLength).toBe(0);
    expect(events(batches.slice(2))).toEqual([{ kind: 'tick', nowMs: 4, wallMs: null }]);
    const bad = { ...batches[2]!, buffer: new ArrayBuffer(16) };
    expect(() => [...readBatch(bad)]).toThrow(/a journal batch is \d+ bytes, this one 16/);
  });
});
