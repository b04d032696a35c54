// Saves bytes as a file through the browser's download (an object URL on a clicked <a download>).
export function download(doc: Document, name: string, bytes: Uint8Array | string, mime: string): void {
  const part = typeof bytes === 'string' ? bytes : bytes.slice();
  const url = URL.createObjectURL(new Blob([part], { type: mime }));
  const a = doc.createElement('a');
  a.href = url;
  a.download = name;
  a.hidden = true;
  doc.body.append(a);
  a.click();
  a.remove();
  // The download has its own reference; the URL can go once the click is handled.
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}

/** `emss-<what>-20261216-2105`: sortable, no characters a file system refuses. */
export function fileStem(what: string, now = new Date()): string {
  const p = (n: number): string => String(n).padStart(2, '0');
  return `emss-${what}-${now.getFullYear()}${p(now.getMonth() + 1)}${p(now.getDate())}-${p(now.getHours())}${p(now.getMinutes())}${p(now.getSeconds())}`;
}
