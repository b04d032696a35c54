// Renders the app icon (public/icons/emss.svg) into the PNGs the web app manifest names, with the
// system headless Chromium (playwright-core, as the e2e tests use): 192 and 512 px, and a maskable
// 512 px one whose drawing sits inside the middle 80 % (the safe zone a launcher may crop to).
// Usage: node web/scripts/make-icons.mjs   (the PNGs are committed; re-run after changing the SVG)
import { chromium } from 'playwright-core';
import { ensureChromium } from './toolchain.mjs';
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';

const ICONS = fileURLToPath(new URL('../../public/icons/', import.meta.url));
const chrome = ensureChromium();
if (!chrome) throw new Error('no Chromium, and none could be installed: set CHROME_PATH or `apt-get install -y chromium`');
const svg = readFileSync(`${ICONS}emss.svg`, 'utf8');
const dataUrl = `data:image/svg+xml;base64,${Buffer.from(svg).toString('base64')}`;

const browser = await chromium.launch({ executablePath: chrome, args: ['--headless', '--no-sandbox', '--disable-gpu'] });
try {
  for (const { file, size, inset, background } of [
    { file: 'icon-192.png', size: 192, inset: 0, background: 'transparent' },
    { file: 'icon-512.png', size: 512, inset: 0, background: 'transparent' },
    { file: 'icon-maskable-512.png', size: 512, inset: 0.1, background: '#0e1318' },
  ]) {
    const page = await browser.newPage({ viewport: { width: size, height: size }, deviceScaleFactor: 1 });
    const pad = Math.round(size * inset);
    await page.setContent(
      `<html><body style="margin:0;background:${background}"><img src="${dataUrl}" style="position:absolute;left:${pad}px;top:${pad}px;width:${size - 2 * pad}px;height:${size - 2 * pad}px"></body></html>`,
    );
    await page.waitForFunction(() => document.images[0]?.complete);
    await page.screenshot({ path: `${ICONS}${file}`, omitBackground: background === 'transparent' });
    await page.close();
    console.log(`wrote public/icons/${file} (${size}×${size})`);
  }
} finally {
  await browser.close();
}
