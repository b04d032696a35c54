// The byte boundary between the core and a robot (design idea 2): a real Create over WebSerial and the
// emulated Create in its own worker both look like this to the core worker. The shape is the team contract.
export interface Transport {
  open(): Promise<void>;
  write(bytes: Uint8Array): Promise<void>;
  onBytes(cb: (b: Uint8Array) => void): void;
  onDisconnect(cb: (reason: string) => void): void;
  close(): Promise<void>;
  /** Things worth a line in the log that do not end the link (a recovered serial error). */
  onNotice?(cb: (message: string) => void): void;
}

/** Why a connection could not be made or was lost; the UI maps each kind to one clear message. */
export type TransportErrorKind =
  | 'no-webserial'
  | 'no-port'
  | 'permission-denied'
  | 'port-busy'
  | 'no-answer'
  | 'no-frames'
  | 'disconnected'
  | 'failed';

export class TransportError extends Error {
  constructor(
    readonly kind: TransportErrorKind,
    message: string,
  ) {
    super(message);
    this.name = 'TransportError';
  }
}

/** Drive Direct with both wheels at 0 mm/s: the stop we try to send whenever a connection ends. */
export const STOP_BYTES: Uint8Array = Uint8Array.of(145, 0, 0, 0, 0);
