// The recording worker's host on a MessageChannel in this thread, for Node tests (the browser runs it
// in a Worker of its own): the same messages, transferred the same way, answered asynchronously.
import { RecordingWriterHost, type ToWriter } from '../../web/src/recording/writer-host';
import type { WriterLink } from '../../web/src/runtime/recording-control';

export function inThreadWriter(): WriterLink & { host: RecordingWriterHost } {
  const ch = new MessageChannel();
  const host = new RecordingWriterHost((m, transfer) => ch.port2.postMessage(m, transfer ?? []), true);
  ch.port2.onmessage = (ev: MessageEvent<ToWriter>) => host.receive(ev.data);
  const link: WriterLink & { host: RecordingWriterHost } = {
    host,
    post: (m, transfer) => ch.port1.postMessage(m, transfer ?? []),
    onMessage: null,
    onError: null,
    terminate: () => {
      ch.port1.close();
      ch.port2.close();
    },
  };
  ch.port1.onmessage = (ev) => link.onMessage?.(ev.data);
  return link;
}
