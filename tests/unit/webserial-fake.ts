// A fake `navigator.serial` on real Web Streams: the bytes, back-pressure and errors go through the same
// ReadableStream/WritableStream machinery Chromium's SerialPort uses.
import type { SerialLike, SerialPortLike, PortInfo } from '../../web/src/transport/webserial';

export class FakePort extends EventTarget implements SerialPortLike {
  readable: ReadableStream<Uint8Array> | null = null;
  writable: WritableStream<Uint8Array> | null = null;
  openedWith: unknown = null;
  written: Uint8Array[] = [];
  openError: Error | null = null;
  closed = 0;
  private rx: ReadableStreamDefaultController<Uint8Array> | null = null;
  private pulled = false;

  constructor(private readonly info: PortInfo = { usbVendorId: 0x0403, usbProductId: 0x6001 }) {
    super();
  }

  getInfo(): PortInfo {
    return this.info;
  }

  async open(options: unknown): Promise<void> {
    if (this.openError) throw this.openError;
    if (this.readable) throw new DOMException('The port is already open.', 'InvalidStateError');
    this.openedWith = options;
    this.pulled = false;
    this.readable = new ReadableStream<Uint8Array>({ start: (c) => void (this.rx = c) });
    this.writable = new WritableStream<Uint8Array>({
      write: (chunk) => {
        if (this.pulled) throw new DOMException('The device has been lost.', 'NetworkError');
        this.written.push(chunk.slice());
      },
    });
  }

  async close(): Promise<void> {
    this.closed += 1;
    this.readable = null;
    this.writable = null;
  }

  /** The robot sends bytes. */
  send(bytes: number[]): void {
    this.rx?.enqueue(Uint8Array.from(bytes));
  }

  /** The USB cable is pulled: the read side errors as Chromium's does, and the port fires `disconnect`. */
  pull(): void {
    this.pulled = true;
    this.rx?.error(new DOMException('The device has been lost.', 'NetworkError'));
    this.dispatchEvent(new Event('disconnect'));
  }

  /**
   * A recoverable read error (BufferOverrunError, FramingError, ParityError, BreakError): as in Chromium,
   * the current `readable` errors and the port, still open, has a fresh one to read on.
   */
  glitch(name: string): void {
    const old = this.rx;
    this.readable = new ReadableStream<Uint8Array>({ start: (c) => void (this.rx = c) });
    old?.error(new DOMException(`A ${name} was detected.`, name));
  }

  writtenBytes(): number[] {
    return this.written.flatMap((c) => [...c]);
  }
}

export class FakeSerial implements SerialLike {
  granted: FakePort[] = [];
  nextRequest: FakePort | Error | null = null;

  async getPorts(): Promise<FakePort[]> {
    return [...this.granted];
  }

  async requestPort(): Promise<FakePort> {
    const next = this.nextRequest;
    if (next instanceof Error) throw next;
    if (!next) throw new DOMException('No port selected by the user.', 'NotFoundError');
    if (!this.granted.includes(next)) this.granted.push(next);
    return next;
  }
}

/** An OI stream frame (opcode 148 reply): 19, n, payload, checksum so that all bytes sum to 0 mod 256. */
export function streamFrame(payload: number[]): number[] {
  const head = [19, payload.length, ...payload];
  const sum = head.reduce((a, b) => a + b, 0);
  return [...head, (256 - (sum & 0xff)) & 0xff];
}

export const tick = (ms = 0): Promise<void> => new Promise((r) => setTimeout(r, ms));
