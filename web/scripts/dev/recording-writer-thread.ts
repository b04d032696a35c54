// The recording worker's host on a Node worker thread, for the recording bench: the writer runs on a
// thread of its own, as in the browser, so the bench sees only what recording costs the Core's thread.
// Bundled by recording-overhead.bench.test.ts (rolldown) before it is started.
import { parentPort } from 'node:worker_threads';
import { RecordingWriterHost, type ToWriter } from '../../src/recording/writer-host';

const port = parentPort!;
const host = new RecordingWriterHost((m, transfer) => port.postMessage(m, (transfer ?? []) as ArrayBuffer[]), false);
port.on('message', (m: ToWriter) => host.receive(m));
