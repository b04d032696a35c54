// A Create on a USB serial adapter through WebSerial. Works in the page and in a dedicated worker (both have
// `navigator.serial` in Chromium); `requestPort` needs the page and a click, so the page asks for the port
// and the core worker re-finds it with `getPorts()` and opens it here.
import { STOP_BYTES, TransportError, type Transport } from './transport';
import { MESSAGES, classifySerialError, recoverableReadError } from './messages';

/** The part of `SerialPort` we use (lets tests supply a fake built on real Web Streams). */
export interface SerialPortLike {
  readonly readable: ReadableStream<Uint8Array> | null;
  readonly writable: WritableStream<Uint8Array> | null;
  open(options: {
    baudRate: number;
    dataBits?: number;
    stopBits?: number;
    parity?: 'none' | 'even' | 'odd';
    flowControl?: 'none' | 'hardware';
    bufferSize?: number;
  }): Promise<void>;
  close(): Promise<void>;
  getInfo?(): PortInfo;
  addEventListener?(type: 'disconnect', cb: () => void): void;
  removeEventListener?(type: 'disconnect', cb: () => void): void;
}

export interface PortInfo {
  usbVendorId?: number;
  usbProductId?: number;
}

/** The part of `navigator.serial` we use. */
export interface SerialLike {
  getPorts(): Promise<SerialPortLike[]>;
  requestPort?(options?: { filters?: PortInfo[] }): Promise<SerialPortLike>;
}

/** The Create's OI runs at 57600 baud, 8 data bits, no parity, 1 stop bit, no flow control (the Create 2 the same at 115200). */
export const CREATE_SERIAL_OPTIONS = {
  baudRate: 57600,
  dataBits: 8,
  stopBits: 1,
  parity: 'none',
  flowControl: 'none',
  bufferSize: 4096,
} as const;

export type SerialState = 'closed' | 'opening' | 'open' | 'closing' | 'disconnected';

export function serialOf(nav: unknown): SerialLike | null {
  const s = (nav as { serial?: SerialLike } | undefined)?.serial;
  return s && typeof s.getPorts === 'function' ? s : null;
}

/** Page side: ask the user for a port (must run inside a click handler). */
export async function requestCreatePort(nav: unknown): Promise<SerialPortLike> {
  const serial = serialOf(nav);
  if (!serial || typeof serial.requestPort !== 'function') {
    throw new TransportError('no-webserial', MESSAGES['no-webserial']);
  }
  try {
    return await serial.requestPort();
  } catch (e) {
    throw classifySerialError(e, 'request');
  }
}

/** Worker side: find the port the page was granted, by its USB ids (or the only/first granted one). */
export async function findGrantedPort(nav: unknown, wanted: PortInfo | null): Promise<SerialPortLike> {
  const serial = serialOf(nav);
  if (!serial) throw new TransportError('no-webserial', MESSAGES['no-webserial']);
  const ports = await serial.getPorts();
  const same = (p: SerialPortLike): boolean => {
    if (!wanted || !p.getInfo) return true;
    const info = p.getInfo();
    return info.usbVendorId === wanted.usbVendorId && info.usbProductId === wanted.usbProductId;
  };
  const port = ports.find(same);
  if (!port) throw new TransportError('no-port', MESSAGES['no-port']);
  return port;
}

export class WebSerialTransport implements Transport {
  private state_: SerialState = 'closed';
  private reader: ReadableStreamDefaultReader<Uint8Array> | null = null;
  private writer: WritableStreamDefaultWriter<Uint8Array> | null = null;
  private bytesCbs: ((b: Uint8Array) => void)[] = [];
  private disconnectCbs: ((reason: string) => void)[] = [];
  private noticeCbs: ((message: string) => void)[] = [];
  /** Recoverable read errors (overrun, framing, parity, break) the link survived. */
  recoveredErrors = 0;
  /** Whether the stop was tried when the link died (tests and the UI report it). */
  stopAttempted = false;
  private readonly onPortDisconnect = (): void => {
    void this.lose(new TransportError('disconnected', MESSAGES.disconnected));
  };

  /** `baudRate`: the robot model's (57600 Create, 115200 Create 2; core/models.ts). */
  constructor(
    private readonly port: SerialPortLike,
    private readonly baudRate: number = CREATE_SERIAL_OPTIONS.baudRate,
  ) {}

  get state(): SerialState {
    return this.state_;
  }

  onBytes(cb: (b: Uint8Array) => void): void {
    this.bytesCbs.push(cb);
  }

  onDisconnect(cb: (reason: string) => void): void {
    this.disconnectCbs.push(cb);
  }

  onNotice(cb: (message: string) => void): void {
    this.noticeCbs.push(cb);
  }

  async open(): Promise<void> {
    if (this.state_ === 'open' || this.state_ === 'opening') return;
    this.state_ = 'opening';
    this.stopAttempted = false;
    try {
      await this.port.open({ ...CREATE_SERIAL_OPTIONS, baudRate: this.baudRate });
    } catch (e) {
      this.state_ = 'closed';
      throw classifySerialError(e, 'open');
    }
    if (!this.port.readable || !this.port.writable) {
      this.state_ = 'closed';
      await this.port.close().catch(() => undefined);
      throw new TransportError('port-busy', MESSAGES['port-busy']);
    }
    this.writer = this.port.writable.getWriter();
    this.reader = this.port.readable.getReader();
    this.port.addEventListener?.('disconnect', this.onPortDisconnect);
    this.state_ = 'open';
    void this.pump(this.reader);
  }

  async write(bytes: Uint8Array): Promise<void> {
    if (this.state_ !== 'open' || !this.writer) {
      throw new TransportError('disconnected', MESSAGES.disconnected);
    }
    try {
      await this.writer.write(bytes);
    } catch (e) {
      const err = classifySerialError(e, 'write');
      void this.lose(err);
      throw err;
    }
  }

  async close(): Promise<void> {
    if (this.state_ !== 'open') return;
    this.state_ = 'closing';
    // A deliberate close still leaves the robot standing.
    await this.tryStop();
    await this.release();
    this.state_ = 'closed';
  }

  private async pump(first: ReadableStreamDefaultReader<Uint8Array>): Promise<void> {
    let reader = first;
    for (;;) {
      try {
        for (;;) {
          const { value, done } = await reader.read();
          if (done) break;
          if (value && value.length) for (const cb of this.bytesCbs) cb(value);
        }
        // The stream ended without our asking: the device went away.
        if (this.state_ === 'open') await this.lose(new TransportError('disconnected', MESSAGES.disconnected));
        return;
      } catch (e) {
        if (this.state_ !== 'open') return;
        // Overrun, framing, parity and break errors end this stream only: Chromium gives the port a new
        // `readable` and reading goes on there. Anything else (or no new stream) is the device gone.
        const note = recoverableReadError(e);
        const next = note ? this.port.readable : null;
        if (note && next && !next.locked) {
          try {
            reader.releaseLock();
          } catch {
            // an errored reader may already be released
          }
          reader = next.getReader();
          this.reader = reader;
          this.recoveredErrors += 1;
          for (const cb of this.noticeCbs) cb(note);
          continue;
        }
        await this.lose(classifySerialError(e, 'read'));
        return;
      }
    }
  }

  /** The link died under us: try the stop, free the port, tell listeners once. Never rejects. */
  private async lose(err: TransportError): Promise<void> {
    if (this.state_ !== 'open') return;
    this.state_ = 'closing';
    await this.tryStop();
    await this.release();
    this.state_ = 'disconnected';
    for (const cb of this.disconnectCbs) {
      try {
        cb(err.message);
      } catch {
        // a listener's bug must not keep the others from hearing about the disconnect
      }
    }
  }

  private async tryStop(): Promise<void> {
    this.stopAttempted = true;
    if (!this.writer) return;
    try {
      await Promise.race([this.writer.write(STOP_BYTES), delay(200)]);
    } catch {
      // the cable is gone; trying costs nothing and matters when only the read side failed
    }
  }

  private async release(): Promise<void> {
    this.port.removeEventListener?.('disconnect', this.onPortDisconnect);
    const reader = this.reader;
    const writer = this.writer;
    this.reader = null;
    this.writer = null;
    if (reader) {
      await reader.cancel().catch(() => undefined);
      try {
        reader.releaseLock();
      } catch {
        // already released
      }
    }
    if (writer) {
      try {
        writer.releaseLock();
      } catch {
        // a pending write keeps the lock; closing the port below settles it
      }
    }
    // Not awaiting the read loop: lose() runs inside it, and the cancel above already ends it.
    await this.port.close().catch(() => undefined);
  }
}

function delay(ms: number): Promise<void> {
  return new Promise((r) => setTimeout(r, ms));
}
