/// <reference types="vite-plugin-pwa/vanillajs" />
// The installed app's service worker (vite.config.ts, `installable`): registered here, in the built app
// only (main.ts imports this module when import.meta.env.PROD). A new version never replaces the running
// one: it waits, and a banner says "update available" with Reload (the page's pagehide stop and the saved
// session run as on any reload) or Later. The first time the app is cached a note says it now works offline;
// where the browser offers installation, an "Install app" button appears in the toolbar.
import { registerSW } from 'virtual:pwa-register';
import { btn, h } from '../ui/dom';

/** A long session on the robot laptop still hears of a new version: the browser checks on navigation, this hourly. */
const UPDATE_CHECK_MS = 60 * 60 * 1000;

interface InstallPrompt extends Event {
  prompt(): Promise<void>;
  userChoice: Promise<{ outcome: 'accepted' | 'dismissed' }>;
}

function banner(id: string, text: string, ...buttons: HTMLButtonElement[]): HTMLElement {
  document.getElementById(id)?.remove();
  const el = h('div', { class: 'pwa-banner', id, role: 'status' }, h('span', {}, text), ...buttons);
  document.body.append(el);
  return el;
}

export function registerApp(): void {
  if (!('serviceWorker' in navigator)) return;
  const updateSW = registerSW({
    immediate: true,
    onNeedRefresh() {
      const el = banner(
        'pwa-update',
        'A new version of emss is available.',
        btn('Reload', () => {
          // The page reloads once the new version controls it. Workbox's own reload only follows an update
          // it started itself; one found by the hourly check or the browser counts as "external" and would
          // leave the old page running under the new service worker.
          navigator.serviceWorker.addEventListener('controllerchange', () => window.location.reload(), { once: true });
          void updateSW(true);
        }, { id: 'pwa-reload' }),
        btn('Later', () => el.remove(), { id: 'pwa-later' }),
      );
    },
    onOfflineReady() {
      const el = banner('pwa-offline-ready', 'emss is cached: it now starts and runs the emulator without a network.', btn('OK', () => el.remove(), { id: 'pwa-offline-ok' }));
    },
    onRegisteredSW(_url, registration) {
      if (registration) setInterval(() => void registration.update().catch(() => undefined), UPDATE_CHECK_MS);
    },
    onRegisterError(e: unknown) {
      console.warn('emss: the service worker could not be registered, so the app will not work offline:', e);
    },
  });
  window.addEventListener('beforeinstallprompt', (e) => {
    e.preventDefault();
    const prompt = e as InstallPrompt;
    const status = document.getElementById('toolbar-status');
    if (!status || document.getElementById('pwa-install')) return;
    const install = btn('Install app', () => {
      install.remove();
      void prompt.prompt();
    }, { id: 'pwa-install', title: 'Install emss as an app on this computer (it works offline)' });
    status.append(install);
  });
  window.addEventListener('appinstalled', () => document.getElementById('pwa-install')?.remove());
}
