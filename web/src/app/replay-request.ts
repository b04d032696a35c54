// `#/replay?file=<name>.mcap` opens a bundled recording (public/recordings/) in the Interface's replay.
// The shell has no /replay page: the request is taken from the address before the router sees it,
// the address becomes #/interface, and the Interface picks the request up (now or when it mounts).

const FILE_NAME = /^[A-Za-z0-9][A-Za-z0-9._-]*\.mcap$/;
let pending: string | null = null;
const listeners = new Set<(file: string) => void>();

/** The recording a hash asks for, or null; throws for a `file` that is not a plain `.mcap` name. */
export function replayFileOf(hash: string): string | null {
  const raw = hash.startsWith('#') ? hash.slice(1) : hash;
  const [path, query = ''] = raw.split('?', 2) as [string, string?];
  if (path !== '/replay') return null;
  const file = new URLSearchParams(query).get('file') ?? '';
  if (!FILE_NAME.test(file)) throw new Error(`#/replay?file=${file}: the file must be the name of a recording in recordings/, like demo.mcap`);
  return file;
}

/** Call before the router starts (and on every hashchange, before the router's own listener). */
export function captureReplayRequest(): void {
  let file: string | null;
  try {
    file = replayFileOf(location.hash);
  } catch (e) {
    console.error(e);
    history.replaceState(null, '', '#/interface');
    return;
  }
  if (!file) return;
  history.replaceState(null, '', '#/interface');
  if (listeners.size) for (const l of listeners) l(file);
  else pending = file;
}

/** The Interface's hook: called with a request made before it mounted, and with every later one. */
export function onReplayRequest(cb: (file: string) => void): void {
  listeners.add(cb);
  if (pending) {
    const f = pending;
    pending = null;
    cb(f);
  }
}
