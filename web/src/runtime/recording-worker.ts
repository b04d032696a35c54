/// <reference lib="webworker" />
// The recording worker, started by the core worker for each recording: it writes the MCAP file from the
// journal batches the core worker hands it (recording/writer-host.ts), so JSON, chunking and zstd never
// run on the Core's thread.
import { RecordingWriterHost, type ToWriter } from '../recording/writer-host';

declare const self: DedicatedWorkerGlobalScope;

const faults = import.meta.env.DEV || import.meta.env.MODE === 'test';
const host = new RecordingWriterHost((m, transfer) => self.postMessage(m, transfer ?? []), faults);

self.onmessage = (ev: MessageEvent<ToWriter>) => {
  const m = ev.data;
  // Fault injection for tests/e2e/recording.e2e.ts: an error that escapes the worker (as a crash or an
  // out-of-memory would end it). Development builds and tests only.
  if (faults && m.type === 'fault' && m.kind === 'throw' && m.message.startsWith('uncaught:')) {
    setTimeout(() => {
      throw new Error(m.message);
    }, 0);
    return;
  }
  host.receive(m);
};
