// The recorder's taps on the Core's path (web/src/recording/journal.ts): a snapshot's JSON goes to the
// journal at 4 Hz (and whenever it carries log entries), the task list only with a change or every
// 10 s, and a journal that throws ends the recording, never the Core's call it taps.
import { describe, expect, it } from 'vitest';
import { JournalingCore, type RecordingHub } from '../../web/src/recording/journal';
import { EventJournal, readBatch, type BatchMessage } from '../../web/src/recording/batch';
import type { RobotCore } from '../../web/src/core/robot';
import { TASKS_EVERY_MS } from '../../web/src/recording/format';

/** A Core that answers the journal's calls from plain values. */
function fakeCore(state: { running: boolean; log: string[] }) {
  const calls: string[] = [];
  const wasm = {
    snapshot_json: () => JSON.stringify({ pose: { x_mm: 1, y_mm: 2, heading_deg: 3 }, task_running: state.running, log: state.log.splice(0).map((message) => ({ level: 'info', source: 'core', message })) }),
    tasks_json: () => (calls.push('tasks_json'), '[]'),
    exploration_section: () => new Uint8Array(4),
    add_task: () => (calls.push('add_task'), 1),
  };
  const inner = { wasm, onSerialBytes: () => calls.push('onSerialBytes'), tick: () => (calls.push('tick'), new Uint8Array(0)), snapshot: () => JSON.parse(wasm.snapshot_json()) };
  return { inner: inner as unknown as RobotCore, calls };
}

function journalled(): { hub: RecordingHub & { t: number; failures: unknown[] }; batches: BatchMessage[] } {
  const batches: BatchMessage[] = [];
  const hub = { t: 0, failures: [] as unknown[], journal: null as EventJournal | null, now: () => hub.t, failed: (e: unknown) => void hub.failures.push(e) };
  hub.journal = new EventJournal((m) => batches.push(m));
  return { hub, batches };
}

describe('the journal taps', () => {
  it('journal snapshots at 4 Hz and with log entries; the task list on a change or every 10 s', () => {
    const state = { running: false, log: [] as string[] };
    const { inner, calls } = fakeCore(state);
    const { hub, batches } = journalled();
    const core = new JournalingCore(inner, hub);
    core.journalStarted(0);
    const snapAt = (t: number) => {
      hub.t = t;
      core.snapshot();
    };
    snapAt(0); // due, first task list
    snapAt(100); // not due, no log: nothing
    state.log.push('hello');
    snapAt(150); // not due, a log entry: in, no task list
    snapAt(250); // due: no change, the task list is not taken again
    state.running = true;
    snapAt(500); // due, task_running flipped: taken
    snapAt(750);
    (core.wasm as unknown as { add_task: () => number }).add_task(); // a task call: taken with the next
    snapAt(1000);
    snapAt(1000 + TASKS_EVERY_MS); // 10 s on: taken
    hub.journal!.flush();
    const snaps = batches.flatMap((b) => [...readBatch(b)]).filter((e) => e.kind === 'snapshot');
    expect(snaps.map((e) => e.kind === 'snapshot' && [e.nowMs, e.snapshot.due, e.snapshot.tasks !== null])).toEqual([
      [0, true, true],
      [150, false, false],
      [250, true, false],
      [500, true, true],
      [750, true, false],
      [1000, true, true],
      [1000 + TASKS_EVERY_MS, true, true],
    ]);
    expect(calls.filter((c) => c === 'tasks_json')).toHaveLength(4);
    const withLog = snaps.find((e) => e.kind === 'snapshot' && e.nowMs === 150);
    expect(withLog?.kind === 'snapshot' && JSON.parse(withLog.snapshot.json).log[0].message).toBe('hello');
  });

  it('an idle task list is taken once, not every 10 s', () => {
    const { inner, calls } = fakeCore({ running: false, log: [] });
    const { hub } = journalled();
    const core = new JournalingCore(inner, hub);
    core.journalStarted(0);
    for (let t = 0; t <= 3 * TASKS_EVERY_MS; t += 250) {
      hub.t = t;
      core.snapshot();
    }
    expect(calls.filter((c) => c === 'tasks_json')).toHaveLength(1);
  });

  it('a journal that throws ends the recording; the Core still gets the bytes and the tick', () => {
    const { inner, calls } = fakeCore({ running: false, log: [] });
    const { hub } = journalled();
    const broke = (): never => {
      throw new Error('journal broke');
    };
    hub.journal!.rx = broke;
    hub.journal!.tick = broke;
    const core = new JournalingCore(inner, hub);
    core.onSerialBytes(Uint8Array.of(1, 2, 3));
    core.tick(15);
    expect(calls).toEqual(['onSerialBytes', 'tick']);
    expect(hub.failures.map((e) => (e as Error).message)).toEqual(['journal broke', 'journal broke']);
  });

  it("stamps the bytes with the loop's own clock reading when it gives one, and reads the hub's clock only when not", () => {
    const { inner } = fakeCore({ running: false, log: [] });
    const { hub, batches } = journalled();
    let reads = 0;
    hub.now = () => (reads++, 500);
    const core = new JournalingCore(inner, hub);
    core.onSerialBytes(Uint8Array.of(1, 2), 123.25);
    expect(reads).toBe(0);
    core.onSerialBytes(Uint8Array.of(3));
    expect(reads).toBe(1);
    hub.journal!.flush();
    const rx = batches.flatMap((b) => [...readBatch(b)]).filter((e) => e.kind === 'rx');
    expect(rx.map((e) => e.kind === 'rx' && [e.nowMs, [...e.bytes]])).toEqual([
      [123.25, [1, 2]],
      [500, [3]],
    ]);
  });
});
