import { afterEach, beforeEach, describe, expect, it } from 'vitest';
import { WebSerialTransport, findGrantedPort, requestCreatePort } from '../../web/src/transport/webserial';
import { MESSAGES } from '../../web/src/transport/messages';
import { STOP_BYTES, TransportError } from '../../web/src/transport/transport';
import { FakePort, FakeSerial, streamFrame, tick } from './webserial-fake';
import { robotModel } from '../../web/src/core/models';

// Any promise rejection nobody handled fails the test that caused it.
const unhandled: unknown[] = [];
const onUnhandled = (r: unknown): void => void unhandled.push(r);
beforeEach(() => {
  unhandled.length = 0;
  process.on('unhandledRejection', onUnhandled);
});
afterEach(() => {
  process.off('unhandledRejection', onUnhandled);
});

/** Split bytes into frames by the OI stream framing, checking each checksum (independent of the transport). */
function framesOf(bytes: number[]): number[][] {
  const frames: number[][] = [];
  let i = 0;
  while (i < bytes.length) {
    expect(bytes[i]).toBe(19);
    const n = bytes[i + 1]!;
    const frame = bytes.slice(i, i + n + 3);
    expect(frame.reduce((a, b) => a + b, 0) & 0xff).toBe(0);
    frames.push(frame.slice(2, 2 + n));
    i += n + 3;
  }
  return frames;
}

describe('WebSerialTransport against a fake navigator.serial', () => {
  it('opens the port at 57600 8N1 without flow control', async () => {
    const port = new FakePort();
    const t = new WebSerialTransport(port);
    await t.open();
    expect(t.state).toBe('open');
    expect(port.openedWith).toMatchObject({ baudRate: 57600, dataBits: 8, stopBits: 1, parity: 'none', flowControl: 'none' });
    await t.close();
  });

  it('opens the port at the Create 2\'s 115200 baud when that model is chosen', async () => {
    const port = new FakePort();
    const t = new WebSerialTransport(port, robotModel('create2').baud);
    await t.open();
    expect(port.openedWith).toMatchObject({ baudRate: 115200, dataBits: 8, stopBits: 1, parity: 'none', flowControl: 'none' });
    await t.close();
  });

  it('delivers frames split across arbitrary chunks, in order and intact', async () => {
    const port = new FakePort();
    const t = new WebSerialTransport(port);
    const got: number[] = [];
    t.onBytes((b) => got.push(...b));
    await t.open();
    // Two frames: bumps + distance (-200 mm as int16 big-endian) + angle (+90°).
    const f1 = streamFrame([7, 0b11, 19, 0xff, 0x38, 20, 0x00, 0x5a]);
    const f2 = streamFrame([7, 0, 19, 0x00, 0x10, 20, 0xff, 0xfe]);
    const all = [...f1, ...f2];
    // Chunks of 1, 3, 2, 7 … bytes, cutting through headers, payloads and checksums.
    const sizes = [1, 3, 2, 7, 1, 5, 100];
    let at = 0;
    for (const n of sizes) {
      port.send(all.slice(at, at + n));
      at += n;
      await tick();
    }
    await tick();
    expect(got).toEqual(all);
    expect(framesOf(got)).toEqual([f1.slice(2, -1), f2.slice(2, -1)]);
    await t.close();
  });

  it('writes command bytes to the port unchanged', async () => {
    const port = new FakePort();
    const t = new WebSerialTransport(port);
    await t.open();
    await t.write(Uint8Array.of(128, 131));
    await t.write(Uint8Array.of(145, 0, 200, 0, 200)); // drive direct, right first: 200, 200
    expect(port.writtenBytes()).toEqual([128, 131, 145, 0, 200, 0, 200]);
    await t.close();
    // A deliberate close also sends the stop last.
    expect(port.writtenBytes().slice(-5)).toEqual([...STOP_BYTES]);
    expect(port.closed).toBe(1);
  });

  it('cable pulled mid-stream: disconnected state, stop attempted, message, no unhandled rejection', async () => {
    const port = new FakePort();
    const t = new WebSerialTransport(port);
    const reasons: string[] = [];
    t.onDisconnect((r) => reasons.push(r));
    await t.open();
    port.send(streamFrame([7, 0]).slice(0, 3)); // half a frame, then the cable goes
    await tick();
    port.pull();
    await tick(250);
    expect(t.state).toBe('disconnected');
    expect(t.stopAttempted).toBe(true);
    expect(reasons).toHaveLength(1); // the read error and the disconnect event are one disconnect
    expect(reasons[0]).toContain('disconnected');
    expect(port.closed).toBe(1);
    // Writing afterwards is a clear, catchable error, not a hang.
    await expect(t.write(Uint8Array.of(137))).rejects.toMatchObject({ kind: 'disconnected' });
    await tick(10);
    expect(unhandled).toEqual([]);
  });

  it('can connect again after a disconnect', async () => {
    const port = new FakePort();
    const t1 = new WebSerialTransport(port);
    await t1.open();
    port.pull();
    await tick(250);
    expect(t1.state).toBe('disconnected');
    const t2 = new WebSerialTransport(port);
    const got: number[] = [];
    t2.onBytes((b) => got.push(...b));
    await t2.open();
    port.send([1, 2, 3]);
    await tick();
    expect(got).toEqual([1, 2, 3]);
    await t2.close();
  });

  it('permission denied on open gives the dialout message and leaves the transport closed', async () => {
    const port = new FakePort();
    port.openError = new DOMException('Failed to open serial port: access denied.', 'SecurityError');
    const t = new WebSerialTransport(port);
    const err = await t.open().then(() => null, (e: unknown) => e);
    expect(err).toBeInstanceOf(TransportError);
    expect((err as TransportError).kind).toBe('permission-denied');
    expect((err as TransportError).message).toContain('dialout');
    expect(t.state).toBe('closed');
    port.openError = null;
    await t.open(); // Connect works again
    expect(t.state).toBe('open');
    await t.close();
  });

  it('a port held by another program is reported as busy', async () => {
    const port = new FakePort();
    port.openError = new DOMException('Failed to open serial port.', 'NetworkError');
    const err = await new WebSerialTransport(port).open().then(() => null, (e: unknown) => e);
    expect((err as TransportError).kind).toBe('port-busy');
    expect((err as TransportError).message).toContain('another program');
  });
});

describe('port selection', () => {
  it('a browser without WebSerial is named and pointed at Chromium/Chrome/Edge', async () => {
    const err = await requestCreatePort({}).then(() => null, (e: unknown) => e);
    expect((err as TransportError).kind).toBe('no-webserial');
    expect(MESSAGES['no-webserial']).toMatch(/Chromium.*Chrome.*Edge/);
  });

  it('closing the chooser is "no port", not a crash', async () => {
    const serial = new FakeSerial();
    const err = await requestCreatePort({ serial }).then(() => null, (e: unknown) => e);
    expect((err as TransportError).kind).toBe('no-port');
  });

  it('the worker finds the port granted in the page by its USB ids', async () => {
    const serial = new FakeSerial();
    const other = new FakePort({ usbVendorId: 1, usbProductId: 2 });
    const create = new FakePort({ usbVendorId: 0x0403, usbProductId: 0x6001 });
    serial.granted.push(other);
    serial.nextRequest = create;
    const picked = await requestCreatePort({ serial });
    const found = await findGrantedPort({ serial }, picked.getInfo!());
    expect(found).toBe(create);
    await expect(findGrantedPort({ serial }, { usbVendorId: 9, usbProductId: 9 })).rejects.toMatchObject({ kind: 'no-port' });
  });

  it('a framing error mid-stream is not a pulled cable: the reader is re-acquired and no byte after it is lost', async () => {
    const port = new FakePort();
    const t = new WebSerialTransport(port);
    const got: number[] = [];
    const notes: string[] = [];
    let lost = 0;
    t.onBytes((b) => got.push(...b));
    t.onNotice((m) => notes.push(m));
    t.onDisconnect(() => void (lost += 1));
    await t.open();
    port.send([1, 2]);
    await tick();
    port.glitch('FramingError');
    await tick();
    port.send([3, 4]);
    await tick();
    port.glitch('BufferOverrunError');
    await tick();
    port.send([5]);
    await tick();
    expect(got).toEqual([1, 2, 3, 4, 5]);
    expect(t.state).toBe('open');
    expect(lost).toBe(0);
    expect(t.recoveredErrors).toBe(2);
    expect(notes[0]).toMatch(/framing error/);
    expect(notes[1]).toMatch(/buffer overrun/);
    expect(port.closed).toBe(0);
    await t.close();
    expect(unhandled).toEqual([]);
  });

  it('a recoverable error with no new readable (the port is gone) ends the link as disconnected', async () => {
    const port = new FakePort();
    const t = new WebSerialTransport(port);
    let reason = '';
    t.onDisconnect((r) => void (reason = r));
    await t.open();
    port.glitch('BreakError');
    port.readable = null;
    await tick(250);
    expect(t.state).toBe('disconnected');
    expect(reason).toMatch(/disconnected/);
  });
});
