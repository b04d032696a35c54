// A fake `navigator.serial` for the page (the chooser) and, by rewriting the core worker's module as Vite
// serves it, for the core worker too (where the port is opened). Each test gives the port's `open(o)`
// body (JavaScript text run in both places): it can refuse, stay silent or stream bytes.
import { openApp, type AppPage } from './browser';

/** `openBody`: the body of the fake port's `async open(o) { … }`; `productId`: its USB product id. */
export function openWithFakeSerialPort(openBody: string, productId = 0x6001): Promise<AppPage> {
  const fake = `
    const __info = { usbVendorId: 0x0403, usbProductId: ${productId} };
    const __port = {
      readable: null, writable: null, getInfo: () => __info,
      addEventListener() {}, removeEventListener() {},
      async open(o) {
        ${openBody}
      },
      async close() { this.readable = null; this.writable = null; },
    };
    const __serial = { getPorts: async () => [__port], requestPort: async () => __port, addEventListener() {} };
    Object.defineProperty(Object.getPrototypeOf(navigator), 'serial', { get: () => __serial, configurable: true });
  `;
  return openApp('#/interface?autoconnect=0', {
    initScript: fake,
    beforeGoto: (page) =>
      page.route('**/src/runtime/core-worker.ts*', async (route) => {
        const res = await route.fetch();
        await route.fulfill({ response: res, body: fake + (await res.text()) });
      }),
  });
}
