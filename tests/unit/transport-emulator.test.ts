// The emulator's "cable" (web/src/transport/emulator.ts): the link opens only once the emulator worker
// says it is powered, so a slow start (WASM and floor plan loading on a busy machine) is not taken for
// a switched-off robot by the Core's one-second no-answer limit.
import { describe, expect, it } from 'vitest';
import { MessagePortTransport } from '../../web/src/transport/emulator';
import { TransportError } from '../../web/src/transport/transport';
import type { PortMessage } from '../../web/src/core/types';

describe('MessagePortTransport', () => {
  it('waits for the emulator’s ready before it counts as open, and then carries bytes', async () => {
    const ch = new MessageChannel();
    const t = new MessagePortTransport(ch.port2, 5_000);
    let opened = false;
    const open = t.open().then(() => (opened = true));
    await new Promise((r) => setTimeout(r, 50));
    expect(opened).toBe(false);
    ch.port1.postMessage({ type: 'ready' } satisfies PortMessage);
    await open;
    expect(opened).toBe(true);
    const got = new Promise<Uint8Array>((resolve) => t.onBytes(resolve));
    ch.port1.postMessage({ type: 'bytes', bytes: new Uint8Array([19, 1, 7]) } satisfies PortMessage);
    expect(Array.from(await got)).toEqual([19, 1, 7]);
    await t.close();
    ch.port1.close();
  });

  it('an emulator that never comes up fails the open naming how long it waited', async () => {
    const ch = new MessageChannel();
    const t = new MessagePortTransport(ch.port2, 100);
    const err = await t.open().then(
      () => null,
      (e: unknown) => e,
    );
    expect(err).toBeInstanceOf(TransportError);
    expect((err as TransportError).kind).toBe('no-answer');
    expect((err as TransportError).message).toMatch(/did not start within 0\.1 s/);
    ch.port1.close();
    ch.port2.close();
  });

  it('without a start wait it is open at once (a far end that is always there)', async () => {
    const ch = new MessageChannel();
    const t = new MessagePortTransport(ch.port2);
    await t.open();
    await expect(t.write(new Uint8Array([128]))).resolves.toBeUndefined();
    ch.port1.close();
    ch.port2.close();
  });
});
