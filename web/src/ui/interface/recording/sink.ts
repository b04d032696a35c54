// Where a recording's file goes as the core worker hands out its pieces. With the File System Access
// API (Chromium's showSaveFilePicker) the pieces are written to the chosen file as they come, so a
// long recording never sits in memory; without it (other browsers, or the picker declined) the
// compressed pieces are kept, compactly, and downloaded as one file at Stop.

interface WritableFile {
  write(data: Uint8Array): Promise<void>;
  close(): Promise<void>;
}
type SavePicker = (o: { suggestedName: string; types: { description: string; accept: Record<string, string[]> }[] }) => Promise<{ createWritable(): Promise<WritableFile> }>;

export interface RecordingSink {
  readonly kind: 'file' | 'download';
  write(bytes: Uint8Array): void;
  /** The file is complete: close it, or download it. Returns the downloaded Blob (download sinks). */
  close(): Promise<Blob | null>;
  readonly bytes: number;
}

export function recordingFileName(at = new Date()): string {
  return `emss-${at.toISOString().slice(0, 19).replace(/[:T]/g, '-')}.mcap`;
}

/** A sink on a file the user picks, or null when the API is missing or the user declined. */
export async function pickFileSink(name: string): Promise<RecordingSink | null> {
  const picker = (window as unknown as { showSaveFilePicker?: SavePicker }).showSaveFilePicker;
  if (!picker) return null;
  let file: WritableFile;
  try {
    const handle = await picker({ suggestedName: name, types: [{ description: 'MCAP recording', accept: { 'application/octet-stream': ['.mcap'] } }] });
    file = await handle.createWritable();
  } catch {
    return null;
  }
  let chain = Promise.resolve();
  let bytes = 0;
  return {
    kind: 'file',
    write(b) {
      bytes += b.length;
      chain = chain.then(() => file.write(b));
    },
    async close() {
      await chain;
      await file.close();
      return null;
    },
    get bytes() {
      return bytes;
    },
  };
}

/** Keeps the pieces and downloads them as `name` at the end. */
export function downloadSink(name: string, doc: Document): RecordingSink {
  const pieces: Uint8Array[] = [];
  let bytes = 0;
  return {
    kind: 'download',
    write(b) {
      pieces.push(b);
      bytes += b.length;
    },
    async close() {
      const blob = new Blob(pieces as BlobPart[], { type: 'application/octet-stream' });
      pieces.length = 0;
      const a = doc.createElement('a');
      a.href = URL.createObjectURL(blob);
      a.download = name;
      doc.body.append(a);
      a.click();
      a.remove();
      setTimeout(() => URL.revokeObjectURL(a.href), 60_000);
      return blob;
    },
    get bytes() {
      return bytes;
    },
  };
}
