// The emulated Create as seen from the core worker: bytes over a MessagePort whose other end is the
// emulator worker. Same Transport as the WebSerial one, so the core cannot tell them apart.
import { STOP_BYTES, TransportError, type Transport } from './transport';
import { MESSAGES } from './messages';
import type { PortMessage } from '../core/types';

export class MessagePortTransport implements Transport {
  private open_ = false;
  private bytesCbs: ((b: Uint8Array) => void)[] = [];
  private disconnectCbs: ((reason: string) => void)[] = [];

  private readyCb: (() => void) | null = null;

  /**
   * `startMs`: wait this long for the emulator's `ready` before the link counts as open (the emulator
   * worker loads its WASM and the floor plan first, seconds on a loaded machine, and the Core's
   * one-second no-answer limit is meant for a switched-off Create, not for that). Absent: open at once.
   */
  constructor(
    private readonly port: MessagePort,
    private readonly startMs: number | null = null,
  ) {}

  onBytes(cb: (b: Uint8Array) => void): void {
    this.bytesCbs.push(cb);
  }

  onDisconnect(cb: (reason: string) => void): void {
    this.disconnectCbs.push(cb);
  }

  async open(): Promise<void> {
    const ready = new Promise<boolean>((resolve) => (this.readyCb = () => resolve(true)));
    this.port.onmessage = (ev: MessageEvent<PortMessage>) => {
      const m = ev.data;
      if (m.type === 'ready') return void this.readyCb?.();
      if (!this.open_) return;
      if (m.type === 'bytes') for (const cb of this.bytesCbs) cb(m.bytes);
      else if (m.type === 'unplugged') {
        this.open_ = false;
        for (const cb of this.disconnectCbs) cb(m.reason || MESSAGES.disconnected);
      }
    };
    this.port.start();
    const startMs = this.startMs;
    if (startMs !== null) {
      let timer: ReturnType<typeof setTimeout> | undefined;
      const late = new Promise<boolean>((resolve) => (timer = setTimeout(() => resolve(false), startMs)));
      const ok = await Promise.race([ready, late]);
      clearTimeout(timer);
      this.readyCb = null;
      if (!ok) throw new TransportError('no-answer', `The emulator did not start within ${startMs / 1000} s (it loads its WASM and the floor plan first): the machine may be overloaded. Click Connect to try again.`);
    }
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
