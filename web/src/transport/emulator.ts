// The emulated Create as seen from the core worker: bytes over a MessagePort whose other end is the
// emulator worker. Same Transport as the WebSerial one, so the core cannot tell them apart.
import { STOP_BYTES, TransportError, type Transport } from './transport';
import { MESSAGES } from './messages';
import type { PortMessage } from '../core/types';

export class MessagePortTransport implements Transport {
  private open_ = false;
  private bytesCbs: ((b: Uint8Array) => void)[] = [];
  private disconnectCbs: ((reason: string) => void)[] = [];

  constructor(private readonly port: MessagePort) {}

  onBytes(cb: (b: Uint8Array) => void): void {
    this.bytesCbs.push(cb);
  }

  onDisconnect(cb: (reason: string) => void): void {
    this.disconnectCbs.push(cb);
  }

  async open(): Promise<void> {
    this.port.onmessage = (ev: MessageEvent<PortMessage>) => {
      const m = ev.data;
      if (!this.open_) return;
      if (m.type === 'bytes') for (const cb of this.bytesCbs) cb(m.bytes);
      else if (m.type === 'unplugged') {
        this.open_ = false;
        for (const cb of this.disconnectCbs) cb(m.reason || MESSAGES.disconnected);
      }
    };
    this.port.start();
    this.open_ = true;
  }

  async write(bytes: Uint8Array): Promise<void> {
    if (!this.open_) throw new TransportError('disconnected', MESSAGES.disconnected);
    const copy = bytes.slice(); // transferred below; the caller keeps its array
    this.port.postMessage({ type: 'bytes', bytes: copy } satisfies PortMessage, [copy.buffer]);
  }

  async close(): Promise<void> {
    if (!this.open_) return;
    await this.write(STOP_BYTES);
    this.open_ = false;
    this.port.close();
  }
}
